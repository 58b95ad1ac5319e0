// Sensor data written as a ROS1 bag that drivers/rosbag_source.h (and ROS's
// own tools: rosbag play, rqt_bag) read back:
//   DIR/murk.bag   the messages, each at its header.stamp (record time = stamp,
//                  at least 1 ns: a bag holds no time 0);
//   DIR/rig.yaml   the topics and calibration files (drivers/rig_file.h);
//   DIR/imu0.yaml, DIR/cam0.yaml (visible), DIR/cam1.yaml (thermal):
//                  EuRoC sensor.yaml files (drivers/kalibr_yaml.h).
// Topics default to the vendor drivers' usual names (RosbagTopics).  The
// round trip is exact: images, IMU doubles, stamps and ground truth come
// back bit-identical, except an image's `frozen` flag and the truth's IMU
// biases, which a bag has no field for.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <string>

#include "drivers/sensor_source.h"

namespace murk::drivers {

struct RosbagTopics {
  std::string imu{"/vectornav/IMU"};                 // VectorNav's vectornav driver
  std::string visible{"/camera/image_raw"};          // Spinnaker / PointGrey camera drivers
  std::string thermal{"/flir_boson/image_raw"};      // the FLIR Boson driver
  std::string ground_truth{"/murk/ground_truth"};
};

class RosbagRecorder : public SensorRecorder {
 public:
  /// Writes into the folder `dir` (created if need be; staged by the caller).
  RosbagRecorder(const std::filesystem::path& dir, const SensorCalibration& calibration,
                 const RosbagTopics& topics = {});
  ~RosbagRecorder() override;

  void Add(const SensorMessage& message) override;
  void AddGroundTruth(const GroundTruthSample& sample) override;
  void Finish() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::filesystem::path dir_;
  SensorCalibration calibration_;
  RosbagTopics topics_;
  std::array<int, kCameraCount> bit_depth_{};  // of each camera's first image; 0: none yet
};

}  // namespace murk::drivers
