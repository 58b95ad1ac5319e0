// A ROS1 bag with a rig file (drivers/rig_file.h) as a SensorSource:
//   sensor_msgs/Imu    on the rig's imu.topic: angular_velocity → ω_B
//                      (rad/s), linear_acceleration → f_B (m/s², specific
//                      force), in the IMU's frame, which is B;
//   sensor_msgs/Image  on each cameras[i].topic: mono8 → the visible camera,
//                      mono16 → the thermal one (raw counts, little- or
//                      big-endian), any row step;
//   nav_msgs/Odometry  on ground_truth.topic, if the rig names one.
// Time is each message's header.stamp (ns), not the bag's record time.
// Messages come in stamp order, IMU samples before images of the same
// stamp.  Everything is checked when the bag is opened: each topic is in
// the bag with its type, each image's encoding and size (against its
// sensor.yaml), stamps strictly increasing per topic; errors are one-line
// ConfigErrors naming the rig file, line and key, e.g.
//   rig.yaml:3: cameras[0].topic: '/cam' is not in run/murk.bag (its topics: /imu, /left)
// The IMU samples and ground truth are held in memory; images are read
// from the bag as they are replayed.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "drivers/rig_file.h"
#include "drivers/sensor_source.h"

namespace murk::drivers {

class RosbagSource : public SensorSource {
 public:
  RosbagSource(const std::string& bag_path, const std::string& rig_path);
  ~RosbagSource() override;

  const SensorCalibration& calibration() const override { return calibration_; }
  std::optional<SensorMessage> Next() override;
  const std::vector<GroundTruthSample>& ground_truth() const override { return ground_truth_; }
  /// The camera's topic ("" when the rig has no such camera).
  std::string camera_origin(CameraId c) const override;

 private:
  struct Impl;  // the bag and its per-camera views (ROS types stay in the .cc)
  std::unique_ptr<Impl> impl_;
  SensorCalibration calibration_;
  std::vector<ImuSample> imu_;
  std::size_t next_imu_{0};
  std::vector<GroundTruthSample> ground_truth_;
};

}  // namespace murk::drivers
