// A rig file: which ROS1 topics carry a rig's sensors and where their
// calibration is, for a bag (drivers/rosbag_source.h) and for the live
// node (apps/ros/ros_node.cc).  YAML:
//
//   imu: {topic: /vectornav/IMU, sensor: imu0.yaml}      # sensor_msgs/Imu
//   cameras:                                             # sensor_msgs/Image
//     - {topic: /camera/image_raw, sensor: cam0.yaml}    # mono8  → visible
//     - {topic: /flir_boson/image_raw, sensor: cam1.yaml, bit_depth: 14}  # mono16 → thermal
//   ground_truth: {topic: /murk/ground_truth}            # optional nav_msgs/Odometry
//
// `sensor` files are EuRoC sensor.yaml files (drivers/kalibr_yaml.h), paths
// relative to the rig file.  A camera's role comes from its images'
// encoding, as in an EuRoC folder: mono8 (or 8UC1) is the visible camera,
// mono16 (or 16UC1, raw counts) the thermal one; at most one of each.
// `bit_depth` (optional) is the significant bits of its pixels: 8 for mono8,
// 16 for mono16 unless given (murk's thermal camera has 14).  Ground truth:
// pose = B in W, twist.linear = v_W (in W, not in the child frame as ROS's
// convention would have it), twist.angular = ω_B; the IMU's biases are not
// recorded.  Unknown keys are errors; every error is a ConfigError
// "FILE:LINE: KEY: what" (FILE: KEY when the key is missing).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "models/camera_calibration.h"
#include "models/imu_spec.h"

namespace murk::drivers {

struct RigFile {
  /// A topic and where it is named, for errors: "rig.yaml:3: cameras[0].topic".
  struct Topic {
    std::string name;
    std::string where;
  };
  struct Camera {
    Topic topic;
    std::string sensor_path;  // resolved against the rig file's folder
    CameraCalibration calibration;
    int bit_depth{0};  // 0: not given (the encoding's)
    std::string bit_depth_where;
  };
  std::string path;
  Topic imu_topic;
  std::string imu_sensor_path;
  ImuNoiseParams imu;
  std::vector<Camera> cameras;  // in file order, at most two
  std::optional<Topic> ground_truth_topic;
};

/// Reads and checks the rig file and the sensor files it names.
RigFile ReadRigFile(const std::string& path);

/// The ROS image encodings murk takes: 1 (mono8, 8UC1) or 2 (mono16,
/// 16UC1) bytes per pixel; 0 for any other.
int BytesPerPixelOf(const std::string& encoding);

}  // namespace murk::drivers
