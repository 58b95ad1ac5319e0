#include "models/config.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace murk {
namespace {

std::string Quote(const std::string& s) { return "'" + s + "'"; }

}  // namespace

std::string FormatDouble(double v) {
  char text[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(text, sizeof text, "%.*g", precision, v);
    if (std::strtod(text, nullptr) == v) break;
  }
  std::string s(text);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // stays a float in YAML
  return s;
}

namespace {

std::vector<std::string> SplitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream in(key);
  std::string part;
  while (std::getline(in, part, '.')) parts.push_back(part);
  return parts;
}

}  // namespace

ConfigDocument LoadConfigDocument(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file + ": cannot open the file");
  ConfigDocument doc;
  doc.file = file;
  try {
    doc.root = YAML::Load(in);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " +
                      e.msg);
  }
  return doc;
}

namespace {

// Sets `key` (dotted) to `value`, creating the maps on the way; `origin`
// names where the assignment came from in errors.
void SetKey(ConfigDocument& doc, const std::string& key, const YAML::Node& value, const std::string& origin) {
  const std::vector<std::string> parts = SplitKey(key);
  for (const auto& p : parts)
    if (p.empty()) throw ConfigError(origin + ": " + key + ": empty key component");
  if (!doc.root || doc.root.IsNull()) doc.root = YAML::Node(YAML::NodeType::Map);
  if (!doc.root.IsMap()) throw ConfigError(doc.file + ":1: the top level must be a map of keys");
  // Walk down, creating maps.  yaml-cpp's operator= assigns into the node it
  // refers to, so the walking handle is moved with reset().
  YAML::Node node;
  node.reset(doc.root);
  std::string walked;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    walked += (i ? "." : "") + parts[i];
    YAML::Node next = node[parts[i]];
    if (!next || next.IsNull()) {
      next = YAML::Node(YAML::NodeType::Map);
      node[parts[i]] = next;
    } else if (!next.IsMap()) {
      throw ConfigError(origin + ": " + key + ": " + walked + " is not a map");
    }
    node.reset(next);
  }
  node[parts.back()] = value;
  doc.overridden[key] = origin;
}

}  // namespace

void ApplyOverride(ConfigDocument& doc, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("--set " + assignment + ": expected key=value, e.g. sensors.imu.rate_hz=200");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError("--set " + key + ": cannot parse value " + Quote(text) + ": " + e.msg);
  }
  SetKey(doc, key, value, "--set " + key);
}

void ApplyOverrideFile(ConfigDocument& doc, const std::string& file) {
  if (!std::filesystem::is_regular_file(file)) throw ConfigError("--set-file " + file + ": no such file");
  const ConfigDocument overlay = LoadConfigDocument(file);
  if (!overlay.root || overlay.root.IsNull()) return;  // an empty overlay sets nothing
  if (!overlay.root.IsMap()) throw ConfigError(file + ":1: a --set-file must be a map of dotted keys to values");
  for (auto it = overlay.root.begin(); it != overlay.root.end(); ++it)
    SetKey(doc, it->first.Scalar(), it->second, file + ":" + std::to_string(it->first.Mark().line + 1));
}

void ApplyOverrides(ConfigDocument& doc, const std::vector<std::string>& overrides) {
  for (const std::string& o : overrides) {
    if (!o.empty() && o[0] == '@') ApplyOverrideFile(doc, o.substr(1));
    else ApplyOverride(doc, o);
  }
}

std::string Locate(const ConfigDocument& doc, const std::string& dotted_key) {
  for (const auto& [o, origin] : doc.overridden)
    if (dotted_key == o || dotted_key.rfind(o + ".", 0) == 0) return origin + ": " + dotted_key;
  YAML::Node node = doc.root;
  int line = 0;
  for (const auto& part : SplitKey(dotted_key)) {
    if (!node || !node.IsMap()) break;
    YAML::Node next;
    for (auto it = node.begin(); it != node.end(); ++it)
      if (it->first.Scalar() == part) {
        line = it->first.Mark().line + 1;
        next = it->second;
      }
    node = next;
  }
  if (line == 0) return doc.file + ": " + dotted_key;  // not in the file: its default
  return doc.file + ":" + std::to_string(line) + ": " + dotted_key;
}

ConfigReader::ConfigReader(const ConfigDocument& doc, YAML::Node node, std::string prefix)
    : doc_(doc), node_(std::move(node)), prefix_(std::move(prefix)) {}

std::string ConfigReader::Join(const char* key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + key;
}

YAML::Node ConfigReader::Child(const char* key) {
  seen_.insert(key);
  if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  for (auto it = node_.begin(); it != node_.end(); ++it)
    if (it->first.Scalar() == key) return it->second;
  return YAML::Node(YAML::NodeType::Undefined);
}

std::string ConfigReader::Where(const YAML::Node& node, const std::string& full) const {
  // A key set on the command line, or inside a value set there, or a
  // section that only an override's dotted key made (a mistyped one).
  const bool in_file = !node.Mark().is_null();
  for (const auto& [o, origin] : doc_.overridden)
    if (full == o || full.rfind(o + ".", 0) == 0 || full.rfind(o + "[", 0) == 0 ||
        (!in_file && o.rfind(full + ".", 0) == 0))
      return origin + ": " + full;
  const int line = in_file ? node.Mark().line + 1 : 0;
  return doc_.file + ":" + std::to_string(line) + ": " + full;
}

void ConfigReader::Fail(const YAML::Node& node, const std::string& full,
                        const std::string& what) const {
  throw ConfigError(Where(node, full) + ": " + what);
}

void ConfigReader::RequireMap(const YAML::Node& node, const std::string& full) const {
  if (!node.IsMap()) Fail(node, full, "expected a map of keys");
}

void ConfigReader::RejectUnknownKeys() const {
  if (!node_ || !node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (seen_.count(key)) continue;
    std::string known;
    for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
    Fail(it->first, prefix_.empty() ? key : prefix_ + "." + key,
         "unknown key (known here: " + known + ")");
  }
}

void ConfigReader::CheckNumber(const YAML::Node& node, const std::string& full, double v,
                               const Check& c) const {
  if (!std::isfinite(v)) Fail(node, full, "must be a finite number");
  auto num = [](double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.15g", x);
    return std::string(text);
  };
  std::ostringstream bound;
  if (c.min && (c.min_exclusive ? !(v > *c.min) : !(v >= *c.min))) {
    bound << "must be " << (c.min_exclusive ? "> " : ">= ") << num(*c.min);
    if (c.max) bound << " and <= " << num(*c.max);
  } else if (c.max && !(v <= *c.max)) {
    bound << "must be <= " << num(*c.max);
    if (c.min) bound << " and >= " << num(*c.min);
  } else {
    return;
  }
  Fail(node, full, bound.str() + ", got " + num(v));
}

void ConfigReader::ReadScalar(const YAML::Node& node, const std::string& full, double& v,
                              const Check& c) {
  if (!node.IsScalar()) Fail(node, full, "expected a number");
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    Fail(node, full, "expected a number, got " + Quote(node.Scalar()));
  }
  CheckNumber(node, full, v, c);
}

void ConfigReader::ReadScalar(const YAML::Node& node, const std::string& full, int& v,
                              const Check& c) {
  std::int64_t wide = v;
  ReadScalar(node, full, wide, c);
  if (wide < std::numeric_limits<int>::min() || wide > std::numeric_limits<int>::max())
    Fail(node, full, "integer out of range");
  v = static_cast<int>(wide);
}

void ConfigReader::ReadScalar(const YAML::Node& node, const std::string& full, std::int64_t& v,
                              const Check& c) {
  if (!node.IsScalar()) Fail(node, full, "expected an integer");
  try {
    v = node.as<std::int64_t>();
  } catch (const YAML::Exception&) {
    Fail(node, full, "expected an integer, got " + Quote(node.Scalar()));
  }
  CheckNumber(node, full, static_cast<double>(v), c);
}

void ConfigReader::ReadScalar(const YAML::Node& node, const std::string& full, std::uint64_t& v,
                              const Check& c) {
  if (!node.IsScalar() || node.Scalar().rfind('-', 0) == 0)
    Fail(node, full, "expected a non-negative integer, got " + Quote(node.Scalar()));
  try {
    v = node.as<std::uint64_t>();
  } catch (const YAML::Exception&) {
    Fail(node, full, "expected a non-negative integer, got " + Quote(node.Scalar()));
  }
  CheckNumber(node, full, static_cast<double>(v), c);
}

void ConfigReader::ReadScalar(const YAML::Node& node, const std::string& full, bool& v,
                              const Check&) {
  if (!node.IsScalar()) Fail(node, full, "expected true or false");
  try {
    v = node.as<bool>();
  } catch (const YAML::Exception&) {
    Fail(node, full, "expected true or false, got " + Quote(node.Scalar()));
  }
}

void ConfigReader::ReadScalar(const YAML::Node& node, const std::string& full, std::string& v,
                              const Check& c) {
  if (!node.IsScalar()) Fail(node, full, "expected a string");
  v = node.Scalar();
  if (c.choices.empty()) return;
  std::string list;
  for (const auto& choice : c.choices) {
    if (choice == v) return;
    list += (list.empty() ? "" : ", ") + choice;
  }
  Fail(node, full, "invalid choice " + Quote(v) + " (choose one of: " + list + ")");
}

void ConfigReader::ReadScalar(const YAML::Node& node, const std::string& full, FilePath& v,
                              const Check&) {
  if (!node.IsScalar()) Fail(node, full, "expected a file path");
  if (node.Scalar().empty()) {  // not set (what the writer writes for an unset path)
    v.path.clear();
    return;
  }
  namespace fs = std::filesystem;
  fs::path p(node.Scalar());
  const bool from_command_line = Where(node, full).rfind("--set ", 0) == 0;
  if (p.is_relative() && !from_command_line) p = fs::path(doc_.file).parent_path() / p;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) Fail(node, full, "file not found: " + p.string());
  v.path = fs::absolute(p).lexically_normal().string();
}

void ConfigReader::ReadScalar(const YAML::Node& node, const std::string& full,
                              Eigen::Vector3d& v, const Check& c) {
  if (!node.IsSequence() || node.size() != 3) Fail(node, full, "expected a list of 3 numbers");
  for (int i = 0; i < 3; ++i) {
    const std::string item = full + "[" + std::to_string(i) + "]";
    ReadScalar(node[i], item, v[i], c);
  }
}

YAML::Node ConfigWriter::Scalar(const Eigen::Vector3d& v) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) list.push_back(FormatDouble(v[i]));
  list.SetStyle(YAML::EmitterStyle::Flow);
  return list;
}

std::string ToYamlText(const YAML::Node& node) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << node;
  return std::string(out.c_str()) + "\n";
}

}  // namespace murk
