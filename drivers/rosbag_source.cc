#include "drivers/rosbag_source.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <array>
#include <map>

#include "drivers/ros_messages.h"
#include "models/params.h"

namespace murk::drivers {

struct RosbagSource::Impl {
  struct Camera {
    std::string topic;  // "" when the rig has no such camera
    int bit_depth{8};
    std::unique_ptr<rosbag::View> view;
    rosbag::View::iterator it;
    std::optional<Image> pending;  // the next image, read ahead for its stamp
  };
  rosbag::Bag bag;
  std::array<Camera, kCameraCount> cameras;

  void ReadAhead(Camera& c) {
    c.pending.reset();
    if (c.it == c.view->end()) return;
    const auto m = c.it->instantiate<sensor_msgs::Image>();
    const CameraId id = &c == &cameras[0] ? CameraId::kVisible : CameraId::kThermal;
    c.pending = FromMsg(*m, id, c.bit_depth);
    ++c.it;
  }
};

RosbagSource::~RosbagSource() = default;

RosbagSource::RosbagSource(const std::string& bag_path, const std::string& rig_path)
    : impl_(std::make_unique<Impl>()) {
  const RigFile rig = ReadRigFile(rig_path);
  calibration_.imu = rig.imu;
  calibration_.rig.visible.enabled = false;
  calibration_.rig.thermal.enabled = false;
  try {
    impl_->bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw ConfigError(bag_path + ": not a ROS1 bag murk can read (" + e.what() + ")");
  }
  rosbag::Bag& bag = impl_->bag;

  // Each rig topic must be in the bag with its type.
  std::map<std::string, std::string> types;
  {
    rosbag::View all(bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) types[c->topic] = c->datatype;
  }
  auto require = [&](const RigFile::Topic& t, const std::string& type) {
    const auto found = types.find(t.name);
    if (found == types.end()) {
      std::string list;
      for (const auto& [name, ignored] : types) list += (list.empty() ? "" : ", ") + name;
      throw ConfigError(t.where + ": '" + t.name + "' is not in " + bag_path + " (its topics: " +
                        (list.empty() ? "none" : list) + ")");
    }
    if (found->second != type)
      throw ConfigError(t.where + ": '" + t.name + "' in " + bag_path + " is " + found->second + ", expected " + type);
  };
  auto where_in_bag = [&](const RigFile::Topic& t, std::size_t k, std::int64_t stamp) {
    return t.where + ": '" + t.name + "' in " + bag_path + ", message " + std::to_string(k + 1) + " (stamp " +
           std::to_string(stamp) + " ns): ";
  };
  auto check_increasing = [&](const RigFile::Topic& t, std::size_t k, std::int64_t stamp, std::int64_t previous) {
    if (k > 0 && stamp <= previous)
      throw ConfigError(where_in_bag(t, k, stamp) + "stamps must increase (it follows " + std::to_string(previous) +
                        " ns)");
  };

  require(rig.imu_topic, "sensor_msgs/Imu");
  {
    rosbag::View v(bag, rosbag::TopicQuery(rig.imu_topic.name));
    for (const rosbag::MessageInstance& mi : v) {
      const ImuSample s = FromMsg(*mi.instantiate<sensor_msgs::Imu>());
      check_increasing(rig.imu_topic, imu_.size(), s.t_ns, imu_.empty() ? 0 : imu_.back().t_ns);
      imu_.push_back(s);
    }
  }

  // Cameras: the role from the first image's encoding; every image checked.
  for (const RigFile::Camera& rc : rig.cameras) {
    require(rc.topic, "sensor_msgs/Image");
    auto view = std::make_unique<rosbag::View>(bag, rosbag::TopicQuery(rc.topic.name));
    int bytes = 0;
    std::size_t k = 0;
    std::int64_t previous = 0;
    for (const rosbag::MessageInstance& mi : *view) {
      const auto m = mi.instantiate<sensor_msgs::Image>();
      const std::int64_t stamp = StampNs(m->header);
      const int b = BytesPerPixelOf(m->encoding);
      if (k == 0) bytes = b;
      const std::string wrong = b != bytes && b != 0 ? "encoding '" + m->encoding + "' after " +
                                                           (bytes == 1 ? "mono8" : "mono16") + " images"
                                                     : CheckImageMsg(*m, rc.calibration.intrinsics, rc.sensor_path);
      if (!wrong.empty()) throw ConfigError(where_in_bag(rc.topic, k, stamp) + wrong);
      check_increasing(rc.topic, k, stamp, previous);
      previous = stamp;
      ++k;
    }
    const CameraId id = bytes == 2 ? CameraId::kThermal : CameraId::kVisible;
    Impl::Camera& cam = impl_->cameras[static_cast<std::size_t>(IndexOf(id))];
    if (!cam.topic.empty())
      throw ConfigError(rc.topic.where + ": '" + rc.topic.name + "' is a second " + (bytes == 2 ? "mono16" : "mono8") +
                        " camera (" + cam.topic + " is the " + NameOf(id) + " one); murk has one of each");
    const int depth = rc.bit_depth > 0 ? rc.bit_depth : 8 * bytes;
    if (depth > 8 * bytes)
      throw ConfigError(rc.bit_depth_where + ": " + std::to_string(depth) + " bits, but the images are mono8");
    cam.topic = rc.topic.name;
    cam.bit_depth = depth;
    cam.view = std::move(view);
    cam.it = cam.view->begin();
    (id == CameraId::kThermal ? calibration_.rig.thermal : calibration_.rig.visible) = rc.calibration;
  }

  if (rig.ground_truth_topic) {
    const RigFile::Topic& t = *rig.ground_truth_topic;
    require(t, "nav_msgs/Odometry");
    rosbag::View v(bag, rosbag::TopicQuery(t.name));
    for (const rosbag::MessageInstance& mi : v) {
      GroundTruthSample s = FromMsg(*mi.instantiate<nav_msgs::Odometry>());
      if (!(std::abs(s.state.q_W_B.norm() - 1.0) < 1e-3))
        throw ConfigError(where_in_bag(t, ground_truth_.size(), s.state.t_ns) + "not a unit quaternion");
      check_increasing(t, ground_truth_.size(), s.state.t_ns, ground_truth_.empty() ? 0 : ground_truth_.back().state.t_ns);
      ground_truth_.push_back(s);
    }
  }
  for (Impl::Camera& c : impl_->cameras)
    if (c.view) impl_->ReadAhead(c);
}

std::string RosbagSource::camera_origin(CameraId c) const {
  return impl_->cameras[static_cast<std::size_t>(IndexOf(c))].topic;
}

std::optional<SensorMessage> RosbagSource::Next() {
  // The earliest of the next IMU sample and each camera's next image; the
  // IMU first on equal stamps.
  std::int64_t best = INT64_MAX;
  int which = -1;  // -1: IMU
  if (next_imu_ < imu_.size()) best = imu_[next_imu_].t_ns;
  for (int c = 0; c < kCameraCount; ++c) {
    const Impl::Camera& cam = impl_->cameras[static_cast<std::size_t>(c)];
    if (cam.pending && cam.pending->t_ns < best) {
      best = cam.pending->t_ns;
      which = c;
    }
  }
  if (which < 0) {
    if (next_imu_ >= imu_.size()) return std::nullopt;
    return SensorMessage(imu_[next_imu_++]);
  }
  Impl::Camera& cam = impl_->cameras[static_cast<std::size_t>(which)];
  SensorMessage m(std::move(*cam.pending));
  impl_->ReadAhead(cam);
  return m;
}

}  // namespace murk::drivers
