// murk's messages ↔ ROS1 messages, for the bag source and recorder and the
// node (built only with ROS1; no other murk header includes ROS).  Exact:
// a double goes into a float64 field and comes back the same; stamps are
// header.stamp in ns.
//   ImuSample    ↔ sensor_msgs/Imu: angular_velocity = ω_B (rad/s),
//                  linear_acceleration = f_B (m/s²), frame "imu" (= B), no
//                  orientation (orientation_covariance[0] = −1, REP 145)
//   Image        ↔ sensor_msgs/Image: mono8 (visible) or mono16 (thermal,
//                  raw counts, little-endian; big-endian read too)
//   GroundTruthSample ↔ nav_msgs/Odometry: pose = B in W, twist.linear =
//                  v_W (in W), twist.angular = ω_B (biases not carried)
#pragma once

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

#include <string>

#include "drivers/sensor_source.h"

namespace murk::drivers {

inline std::int64_t StampNs(const std_msgs::Header& h) { return static_cast<std::int64_t>(h.stamp.toNSec()); }
/// t_ns as a ros::Time; std::invalid_argument if negative.
ros::Time RosTime(std::int64_t t_ns);

ImuSample FromMsg(const sensor_msgs::Imu& m);
sensor_msgs::Imu ToMsg(const ImuSample& s, std::uint32_t seq);

/// "" if `m` is a mono8 or mono16 image of the size `calibration` (read
/// from `sensor_path`) gives, else what is wrong ("encoding 'rgb8':
/// expected …", "640×480 pixels, but cam0.yaml says resolution …").
std::string CheckImageMsg(const sensor_msgs::Image& m, const CameraIntrinsics& calibration,
                          const std::string& sensor_path);
/// A checked message as murk's Image (rows packed, host byte order).
Image FromMsg(const sensor_msgs::Image& m, CameraId camera, int bit_depth);
sensor_msgs::Image ToMsg(const Image& im, std::uint32_t seq);

GroundTruthSample FromMsg(const nav_msgs::Odometry& m);
nav_msgs::Odometry ToMsg(const GroundTruthSample& g, std::uint32_t seq);

}  // namespace murk::drivers
