#include "drivers/rig_file.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>

#include "drivers/kalibr_yaml.h"
#include "models/params.h"

namespace murk::drivers {
namespace fs = std::filesystem;
namespace {

// The rig file's YAML with its path, for "FILE:LINE: KEY: what" errors.
struct Doc {
  std::string path;

  std::string Where(const YAML::Node& at, const std::string& key) const {
    const bool line = at.IsDefined() && at.Mark().line >= 0;
    return path + (line ? ":" + std::to_string(at.Mark().line + 1) : "") + ": " + key;
  }
  [[noreturn]] void Fail(const YAML::Node& at, const std::string& key, const std::string& what) const {
    throw ConfigError(Where(at, key) + ": " + what);
  }
  // A map with only `allowed` keys.
  void RequireMap(const YAML::Node& n, const std::string& key, const std::set<std::string>& allowed) const {
    if (!n.IsMap()) Fail(n, key, "expected a map");
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (allowed.count(k) == 0) Fail(kv.first, key + "." + k, "unknown key");
    }
  }
  YAML::Node Required(const YAML::Node& map, const YAML::Node& map_at, const std::string& key,
                      const std::string& child) const {
    const YAML::Node n = map[child];
    if (!n) Fail(map_at, key + "." + child, "missing");
    return n;
  }
  std::string Text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar() || n.Scalar().empty()) Fail(n, key, "expected a name");
    return n.Scalar();
  }
  std::string Topic(const YAML::Node& map, const std::string& key) const {
    const YAML::Node n = Required(map, map, key, "topic");
    const std::string t = Text(n, key + ".topic");
    if (t[0] != '/') Fail(n, key + ".topic", "'" + t + "': expected a global topic name (starting with '/')");
    return t;
  }
  // A sensor file, relative to the rig file, that must exist.
  std::string Sensor(const YAML::Node& map, const std::string& key) const {
    const YAML::Node n = Required(map, map, key, "sensor");
    fs::path p = Text(n, key + ".sensor");
    if (p.is_relative()) p = fs::path(path).parent_path() / p;
    if (!fs::is_regular_file(p)) Fail(n, key + ".sensor", "file not found: " + p.string());
    return p.lexically_normal().string();
  }
};

}  // namespace

int BytesPerPixelOf(const std::string& encoding) {
  if (encoding == "mono8" || encoding == "8UC1") return 1;
  if (encoding == "mono16" || encoding == "16UC1") return 2;
  return 0;
}

RigFile ReadRigFile(const std::string& path) {
  const Doc d{path};
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot read the rig file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(path + ":1: a rig file must be a map of keys (imu, cameras, ground_truth)");
  d.RequireMap(root, "", {"imu", "cameras", "ground_truth"});

  RigFile rig;
  rig.path = path;
  const YAML::Node imu = root["imu"];
  if (!imu) throw ConfigError(path + ": imu: missing");
  d.RequireMap(imu, "imu", {"topic", "sensor"});
  rig.imu_topic = {d.Topic(imu, "imu"), d.Where(imu["topic"], "imu.topic")};
  rig.imu_sensor_path = d.Sensor(imu, "imu");
  rig.imu = ReadImuSensorYaml(rig.imu_sensor_path);

  const YAML::Node cameras = root["cameras"];
  if (cameras) {
    if (!cameras.IsSequence()) d.Fail(cameras, "cameras", "expected a list of {topic, sensor}");
    if (cameras.size() > 2) d.Fail(cameras, "cameras", "at most two: one visible (mono8), one thermal (mono16)");
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      const std::string key = "cameras[" + std::to_string(i) + "]";
      const YAML::Node c = cameras[i];
      d.RequireMap(c, key, {"topic", "sensor", "bit_depth"});
      RigFile::Camera cam;
      cam.topic = {d.Topic(c, key), d.Where(c["topic"], key + ".topic")};
      for (const RigFile::Camera& other : rig.cameras)
        if (other.topic.name == cam.topic.name) d.Fail(c["topic"], key + ".topic", "'" + cam.topic.name + "' listed twice");
      cam.sensor_path = d.Sensor(c, key);
      cam.calibration = ReadCameraSensorYaml(cam.sensor_path);
      if (const YAML::Node b = c["bit_depth"]) {
        int v = 0;
        try {
          v = b.as<int>();
        } catch (const YAML::Exception&) {
          d.Fail(b, key + ".bit_depth", "expected a whole number");
        }
        if (v < 1 || v > 16) d.Fail(b, key + ".bit_depth", "must lie in [1, 16]");
        cam.bit_depth = v;
        cam.bit_depth_where = d.Where(b, key + ".bit_depth");
      }
      rig.cameras.push_back(std::move(cam));
    }
  }
  if (const YAML::Node gt = root["ground_truth"]) {
    d.RequireMap(gt, "ground_truth", {"topic"});
    rig.ground_truth_topic = RigFile::Topic{d.Topic(gt, "ground_truth"), d.Where(gt["topic"], "ground_truth.topic")};
  }
  return rig;
}

}  // namespace murk::drivers
