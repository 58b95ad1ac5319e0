// The vocabulary of parameter structs: field checks, file paths and the
// configuration error.  Parameter structs list their fields in a
// `template <class V> void Visit(V& v)` member, `v("key", field, Check)`;
// models/config.h reads and writes them as YAML.  This header includes no
// file parser, so the estimator and the controller can declare parameters.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace murk {

/// A user's configuration mistake; `what()` is one line naming file, line and key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Shortest decimal text that reads back as the same double ("0.1", "200.0").
std::string FormatDouble(double v);

/// The YAML names of an enum's values, for the reader (an unknown name is
/// an "invalid choice" naming them all) and the writer: specialise it as
///   template <> struct EnumNames<E> {
///     static constexpr std::pair<E, const char*> kNames[] = {{E::kA, "a"}, …};
///   };
template <class E>
struct EnumNames;

/// The YAML name of `value` (EnumNames<E>).
template <class E>
const char* NameOfValue(E value) {
  for (const auto& [v, name] : EnumNames<E>::kNames)
    if (v == value) return name;
  return "?";
}

/// The value whose YAML name is `name` (EnumNames<E>); nullopt for none.
template <class E>
std::optional<E> ValueOfName(const std::string& name) {
  for (const auto& [v, n] : EnumNames<E>::kNames)
    if (name == n) return v;
  return std::nullopt;
}

/// A check attached to one field: an inclusive or exclusive numeric range, or
/// a set of allowed strings.
struct Check {
  std::optional<double> min;
  std::optional<double> max;
  bool min_exclusive{false};
  std::vector<std::string> choices;
};
inline Check Positive() { return Check{0.0, std::nullopt, true, {}}; }
inline Check NonNegative() { return Check{0.0, std::nullopt, false, {}}; }
inline Check InRange(double lo, double hi) { return Check{lo, hi, false, {}}; }
inline Check OneOf(std::vector<std::string> choices) {
  return Check{std::nullopt, std::nullopt, false, std::move(choices)};
}

/// A path to an input file.  Read relative to the folder of the YAML file
/// that names it (relative to the working directory for `--set`); the reader
/// checks that the file exists and stores the absolute path.  Empty: not set.
struct FilePath {
  std::string path;
};

}  // namespace murk
