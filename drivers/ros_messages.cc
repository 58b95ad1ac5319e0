#include "drivers/ros_messages.h"

#include "drivers/rig_file.h"

namespace murk::drivers {

ros::Time RosTime(std::int64_t t_ns) {
  if (t_ns < 0) throw std::invalid_argument("ROS1 has no negative stamp (" + std::to_string(t_ns) + " ns)");
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(t_ns));
  return t;
}

ImuSample FromMsg(const sensor_msgs::Imu& m) {
  return {StampNs(m.header), Eigen::Vector3d(m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z),
          Eigen::Vector3d(m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z)};
}

sensor_msgs::Imu ToMsg(const ImuSample& s, std::uint32_t seq) {
  sensor_msgs::Imu m;
  m.header.seq = seq;
  m.header.stamp = RosTime(s.t_ns);
  m.header.frame_id = "imu";
  m.orientation_covariance[0] = -1.0;
  m.angular_velocity.x = s.omega_B.x();
  m.angular_velocity.y = s.omega_B.y();
  m.angular_velocity.z = s.omega_B.z();
  m.linear_acceleration.x = s.f_B.x();
  m.linear_acceleration.y = s.f_B.y();
  m.linear_acceleration.z = s.f_B.z();
  return m;
}

std::string CheckImageMsg(const sensor_msgs::Image& m, const CameraIntrinsics& calibration,
                          const std::string& sensor_path) {
  const int b = BytesPerPixelOf(m.encoding);
  if (b == 0) return "encoding '" + m.encoding + "': expected mono8 (visible) or mono16 (thermal)";
  if (static_cast<int>(m.width) != calibration.width || static_cast<int>(m.height) != calibration.height)
    return std::to_string(m.width) + "×" + std::to_string(m.height) + " pixels, but " + sensor_path + " says resolution " +
           std::to_string(calibration.width) + "×" + std::to_string(calibration.height);
  if (m.step < m.width * static_cast<std::uint32_t>(b) || m.data.size() < std::size_t{m.step} * m.height)
    return "step " + std::to_string(m.step) + " and " + std::to_string(m.data.size()) + " bytes do not hold " +
           std::to_string(m.width) + "×" + std::to_string(m.height) + " pixels";
  return "";
}

Image FromMsg(const sensor_msgs::Image& m, CameraId camera, int bit_depth) {
  Image im;
  im.t_ns = StampNs(m.header);
  im.camera = camera;
  const bool wide = camera == CameraId::kThermal;
  im.format = wide ? Image::Format::kMono16 : Image::Format::kMono8;
  im.width = static_cast<int>(m.width);
  im.height = static_cast<int>(m.height);
  im.bit_depth = bit_depth;
  const std::size_t row = m.width * (wide ? 2u : 1u);
  im.data.resize(row * m.height);
  for (std::size_t y = 0; y < m.height; ++y)
    std::copy_n(m.data.begin() + static_cast<std::ptrdiff_t>(y * m.step), row,
                im.data.begin() + static_cast<std::ptrdiff_t>(y * row));
  if (wide && m.is_bigendian)
    for (std::size_t k = 0; k + 1 < im.data.size(); k += 2) std::swap(im.data[k], im.data[k + 1]);
  return im;
}

sensor_msgs::Image ToMsg(const Image& im, std::uint32_t seq) {
  const bool wide = im.format == Image::Format::kMono16;
  sensor_msgs::Image m;
  m.header.seq = seq;
  m.header.stamp = RosTime(im.t_ns);
  m.header.frame_id = im.camera == CameraId::kThermal ? "flir_boson" : "camera";
  m.width = static_cast<std::uint32_t>(im.width);
  m.height = static_cast<std::uint32_t>(im.height);
  m.encoding = wide ? "mono16" : "mono8";
  m.is_bigendian = 0;  // murk's 16-bit pixels are little-endian (x86, ARM)
  m.step = m.width * (wide ? 2u : 1u);
  m.data = im.data;
  return m;
}

GroundTruthSample FromMsg(const nav_msgs::Odometry& m) {
  GroundTruthSample s;
  s.biases_known = false;  // Odometry has no field for them
  s.state.t_ns = StampNs(m.header);
  const auto& p = m.pose.pose;
  s.state.p_W_B = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  s.state.q_W_B = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  s.state.v_W = Eigen::Vector3d(m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z);
  s.state.omega_B = Eigen::Vector3d(m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z);
  return s;
}

nav_msgs::Odometry ToMsg(const GroundTruthSample& g, std::uint32_t seq) {
  const VehicleState& s = g.state;
  nav_msgs::Odometry m;
  m.header.seq = seq;
  m.header.stamp = RosTime(s.t_ns);
  m.header.frame_id = "world";
  m.child_frame_id = "body";
  m.pose.pose.position.x = s.p_W_B.x();
  m.pose.pose.position.y = s.p_W_B.y();
  m.pose.pose.position.z = s.p_W_B.z();
  m.pose.pose.orientation.w = s.q_W_B.w();
  m.pose.pose.orientation.x = s.q_W_B.x();
  m.pose.pose.orientation.y = s.q_W_B.y();
  m.pose.pose.orientation.z = s.q_W_B.z();
  m.twist.twist.linear.x = s.v_W.x();
  m.twist.twist.linear.y = s.v_W.y();
  m.twist.twist.linear.z = s.v_W.z();
  m.twist.twist.angular.x = s.omega_B.x();
  m.twist.twist.angular.y = s.omega_B.y();
  m.twist.twist.angular.z = s.omega_B.z();
  return m;
}

}  // namespace murk::drivers
