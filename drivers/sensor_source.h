// A source of sensor data: a time-ordered stream of IMU samples and camera
// images, with the calibration that goes with them.  What the filter needs
// from anything that has sensors: a dataset on disk (drivers/euroc_dataset.h),
// a bag, a live driver.  Like estimator/ and controller/, drivers/ never
// sees MuJoCo or OpenGL.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "models/camera_calibration.h"
#include "models/imu_spec.h"
#include "models/messages.h"

namespace murk::drivers {

/// What the sensors' files or drivers say of them.
struct SensorCalibration {
  RigCalibration rig;  // a camera the source does not have is disabled
  ImuNoiseParams imu;
};

/// The truth at a time, when a source has it (a motion-capture system, the
/// simulator): the state (its body rate may be unknown, then zero) and the
/// IMU's biases, if the source knows them (a bag's nav_msgs/Odometry does
/// not: `biases_known` false, the biases zero).
struct GroundTruthSample {
  VehicleState state;
  Eigen::Vector3d gyro_bias{Eigen::Vector3d::Zero()};
  Eigen::Vector3d accel_bias{Eigen::Vector3d::Zero()};
  bool biases_known{true};
};

class SensorSource {
 public:
  virtual ~SensorSource() = default;
  virtual const SensorCalibration& calibration() const = 0;
  /// The next message in time order (IMU samples before images of the same
  /// stamp); nullopt at the end.
  virtual std::optional<SensorMessage> Next() = 0;
  /// The whole ground truth in time order; empty when the source has none.
  virtual const std::vector<GroundTruthSample>& ground_truth() const = 0;
  /// Where the camera's images come from (a folder, a topic); "" when the
  /// source has no such camera.
  virtual std::string camera_origin(CameraId camera) const = 0;
  /// Cameras the source has beyond the filter's one visible and one
  /// thermal camera (not replayed).
  virtual std::vector<std::string> unused_cameras() const { return {}; }
};

/// The other way round: sensor data written out, for murk or other tools
/// (drivers/recording.h).  A recorder writes into a folder its caller
/// stages (models/output_folder.h), so nothing half-written is left under
/// the user's name.
class SensorRecorder {
 public:
  virtual ~SensorRecorder() = default;
  /// Each stream (the IMU, each camera, the truth) in time order; the
  /// streams may interleave in any order (a simulator delivers a frame
  /// after the IMU samples of its exposure).
  virtual void Add(const SensorMessage& message) = 0;
  virtual void AddGroundTruth(const GroundTruthSample& sample) = 0;
  /// Writes the calibration and closes the files (checking every write).
  virtual void Finish() = 0;
};

}  // namespace murk::drivers
