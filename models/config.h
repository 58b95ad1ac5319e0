// Parameter structs read from and written to YAML by one visitor.
//
// A parameter struct declares each field once, with its default beside it,
// and lists its fields in a `Visit` member:
//
//   struct ImuNoiseParams {
//     double rate_hz{200.0};
//     template <class V> void Visit(V& v) { v("rate_hz", rate_hz, Positive()); }
//   };
//
// `ConfigReader` fills the struct from a YAML map and rejects unknown keys,
// wrong types and values that fail their check; `ConfigWriter` turns it back
// into YAML (the effective configuration of a run).  Every error names the
// file, the line and the dotted key: "scenarios/hover.yaml:12: sensors.imu.rate_hz:
// must be > 0, got -200".  Keys set with `--set` are reported as
// "--set sensors.imu.rate_hz" instead of a file line.
#pragma once

#include <yaml-cpp/yaml.h>

#include "models/params.h"

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace murk {

/// One parsed YAML document with its origin, plus the keys overridden by
/// `--set` or a `--set-file`, each with where it was set ("--set KEY" or
/// "FILE:LINE"), for messages.
struct ConfigDocument {
  YAML::Node root;
  std::string file;                              // as the user named it, for messages
  std::map<std::string, std::string> overridden;  // dotted key → where it was set
};

/// Parses a YAML file into a document; missing file or broken YAML → ConfigError.
ConfigDocument LoadConfigDocument(const std::string& file);

/// Applies "a.b.c=value" to the document (value parsed as YAML); creates the
/// maps on the way.  A malformed assignment → ConfigError naming `--set`.
void ApplyOverride(ConfigDocument& doc, const std::string& assignment);

/// Applies a `--set-file`: a YAML map of dotted keys to values, each as one
/// `--set` (`estimator.ekf.max_landmarks: 30`), in the file's order; its
/// errors, and later ones about its keys, name FILE:LINE.
void ApplyOverrideFile(ConfigDocument& doc, const std::string& file);

/// The command line's overrides in order: "KEY=VALUE" (`--set`) or
/// "@FILE" (`--set-file FILE`; no key begins with @).
void ApplyOverrides(ConfigDocument& doc, const std::vector<std::string>& overrides);

/// "file:line: key" for a dotted key of the document ("--set key: key" when set
/// on the command line), for checks that span several fields.
std::string Locate(const ConfigDocument& doc, const std::string& dotted_key);

template <class T, class = void>
struct IsSection : std::false_type {};
/// True for parameter structs: those with a `Visit` member.
template <class T>
struct IsSection<T, std::void_t<decltype(std::declval<T&>().Visit(std::declval<int&>()))>>
    : std::true_type {};

/// Reads a YAML map into a parameter struct; see the file comment.
class ConfigReader {
 public:
  ConfigReader(const ConfigDocument& doc, YAML::Node node, std::string prefix);

  /// Reads every field of `params` from the document root and rejects unknown keys.
  template <class S>
  static void Read(const ConfigDocument& doc, S& params) {
    if (doc.root && !doc.root.IsNull() && !doc.root.IsMap())
      throw ConfigError(doc.file + ":1: the top level must be a map of keys");
    ConfigReader reader(doc, doc.root, "");
    params.Visit(reader);
    reader.RejectUnknownKeys();
  }

  template <class T>
  void operator()(const char* key, T& value, const Check& check = {}) {
    const YAML::Node node = Child(key);
    if (!node) return;  // absent: the default stays
    const std::string full = Join(key);
    if constexpr (IsSection<T>::value) {
      RequireMap(node, full);
      ConfigReader sub(doc_, node, full);
      value.Visit(sub);
      sub.RejectUnknownKeys();
    } else if constexpr (IsVector<T>::value) {
      if (!node.IsSequence()) Fail(node, full, "expected a list");
      T items;
      for (std::size_t i = 0; i < node.size(); ++i) {
        const std::string item_key = full + "[" + std::to_string(i) + "]";
        typename T::value_type item{};
        ReadItem(node[i], item_key, item, check);
        items.push_back(std::move(item));
      }
      value = std::move(items);
    } else {
      ReadItem(node, full, value, check);
    }
  }

  /// Fails on any key of this map that no `operator()` call asked for.
  void RejectUnknownKeys() const;

 private:
  template <class T>
  struct IsVector : std::false_type {};
  template <class T, class A>
  struct IsVector<std::vector<T, A>> : std::true_type {};

  template <class T>
  void ReadItem(const YAML::Node& node, const std::string& full, T& value, const Check& check) {
    if constexpr (IsSection<T>::value) {
      RequireMap(node, full);
      ConfigReader sub(doc_, node, full);
      value.Visit(sub);
      sub.RejectUnknownKeys();
    } else if constexpr (std::is_enum_v<T>) {
      std::vector<std::string> names;
      for (const auto& [v, name] : EnumNames<T>::kNames) names.emplace_back(name);
      std::string text;
      ReadScalar(node, full, text, OneOf(names));
      value = *ValueOfName<T>(text);  // OneOf refused any other name
    } else {
      ReadScalar(node, full, value, check);
    }
  }

  YAML::Node Child(const char* key);
  std::string Join(const char* key) const;
  void RequireMap(const YAML::Node& node, const std::string& full) const;
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& full,
                         const std::string& what) const;
  std::string Where(const YAML::Node& node, const std::string& full) const;

  void ReadScalar(const YAML::Node& node, const std::string& full, double& v, const Check& c);
  void ReadScalar(const YAML::Node& node, const std::string& full, int& v, const Check& c);
  void ReadScalar(const YAML::Node& node, const std::string& full, std::int64_t& v,
                  const Check& c);
  void ReadScalar(const YAML::Node& node, const std::string& full, std::uint64_t& v,
                  const Check& c);
  void ReadScalar(const YAML::Node& node, const std::string& full, bool& v, const Check& c);
  void ReadScalar(const YAML::Node& node, const std::string& full, std::string& v,
                  const Check& c);
  void ReadScalar(const YAML::Node& node, const std::string& full, FilePath& v, const Check& c);
  void ReadScalar(const YAML::Node& node, const std::string& full, Eigen::Vector3d& v,
                  const Check& c);
  void CheckNumber(const YAML::Node& node, const std::string& full, double v,
                   const Check& c) const;

  const ConfigDocument& doc_;
  YAML::Node node_;
  std::string prefix_;
  std::set<std::string> seen_;
};

/// Writes a parameter struct as YAML (the effective configuration).
class ConfigWriter {
 public:
  explicit ConfigWriter(YAML::Node node) : node_(std::move(node)) {}

  template <class S>
  static YAML::Node Write(S& params) {
    YAML::Node root(YAML::NodeType::Map);
    ConfigWriter writer(root);
    params.Visit(writer);
    return root;
  }

  template <class T>
  void operator()(const char* key, T& value, const Check& = {}) {
    node_[key] = ToNode(value);
  }

 private:
  template <class T>
  static YAML::Node ToNode(T& value) {
    if constexpr (IsSection<T>::value) {
      return Write(value);
    } else {
      return Scalar(value);
    }
  }
  template <class T, class A>
  static YAML::Node ToNode(std::vector<T, A>& values) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (auto& v : values) list.push_back(ToNode(v));
    return list;
  }
  template <class T>
  static YAML::Node Scalar(const T& v) {
    if constexpr (std::is_enum_v<T>) return YAML::Node(std::string(NameOfValue(v)));
    else return YAML::Node(v);
  }
  static YAML::Node Scalar(double v) { return YAML::Node(FormatDouble(v)); }
  static YAML::Node Scalar(const FilePath& v) { return YAML::Node(v.path); }
  static YAML::Node Scalar(const Eigen::Vector3d& v);

  YAML::Node node_;
};

/// Emits a YAML node as block-style text.
std::string ToYamlText(const YAML::Node& node);

}  // namespace murk
