#include "drivers/recording.h"

#include "drivers/euroc_dataset.h"
#include "drivers/euroc_recorder.h"
#include "models/params.h"

namespace murk::drivers {
namespace {

bool IsBag(const std::string& path) { return path.size() > 4 && path.compare(path.size() - 4, 4, ".bag") == 0; }

[[noreturn]] void NoRosbag(const std::string& what) {
  throw ConfigError(what + ": a ROS1 bag, but this murk was built without ROS1 (tools/murk installs it; rebuild)");
}

}  // namespace

bool HaveRosbag() { return false; }

std::unique_ptr<SensorSource> OpenRecording(const std::string& path, const std::string& rig) {
  if (IsBag(path)) NoRosbag(path);
  if (!rig.empty()) throw ConfigError("--calib " + rig + ": only a ROS1 bag takes a rig file (an EuRoC folder has sensor.yaml files)");
  return std::make_unique<EurocDataset>(path);
}

std::unique_ptr<SensorRecorder> MakeRecorder(const std::string& format, const std::filesystem::path& dir,
                                             const SensorCalibration& calibration) {
  if (format == "euroc") return std::make_unique<EurocRecorder>(dir, calibration);
  if (format == "bag") NoRosbag("--record bag");
  throw ConfigError("--record " + format + ": expected euroc or bag");
}

}  // namespace murk::drivers
