#include "drivers/rosbag_recorder.h"

#include <rosbag/bag.h>

#include "drivers/kalibr_yaml.h"
#include "drivers/ros_messages.h"
#include "models/output_folder.h"
#include "models/params.h"

namespace murk::drivers {
namespace {

// The bag's record time: the stamp, but never 0 (rosbag refuses times
// before ros::TIME_MIN).
ros::Time RecordTimeOf(std::int64_t t_ns) { return std::max(RosTime(t_ns), ros::TIME_MIN); }

}  // namespace

struct RosbagRecorder::Impl {
  rosbag::Bag bag;
  std::uint32_t seq_imu{0}, seq_image[kCameraCount]{}, seq_truth{0};  // header.seq per topic
};

RosbagRecorder::RosbagRecorder(const std::filesystem::path& dir, const SensorCalibration& calibration,
                               const RosbagTopics& topics)
    : impl_(std::make_unique<Impl>()), dir_(dir), calibration_(calibration), topics_(topics) {
  std::filesystem::create_directories(dir_);
  try {
    impl_->bag.open((dir_ / "murk.bag").string(), rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error((dir_ / "murk.bag").string() + ": cannot write (" + e.what() + ")");
  }
}

RosbagRecorder::~RosbagRecorder() = default;

void RosbagRecorder::Add(const SensorMessage& message) {
  if (const ImuSample* s = std::get_if<ImuSample>(&message)) {
    const sensor_msgs::Imu m = ToMsg(*s, impl_->seq_imu++);
    impl_->bag.write(topics_.imu, RecordTimeOf(s->t_ns), m);
    return;
  }
  const Image& im = std::get<Image>(message);
  const int c = IndexOf(im.camera);
  if (bit_depth_[static_cast<std::size_t>(c)] == 0) bit_depth_[static_cast<std::size_t>(c)] = im.bit_depth;
  const sensor_msgs::Image m = ToMsg(im, impl_->seq_image[c]++);
  impl_->bag.write(im.camera == CameraId::kThermal ? topics_.thermal : topics_.visible, RecordTimeOf(im.t_ns), m);
}

void RosbagRecorder::AddGroundTruth(const GroundTruthSample& sample) {
  const nav_msgs::Odometry m = ToMsg(sample, impl_->seq_truth++);
  impl_->bag.write(topics_.ground_truth, RecordTimeOf(sample.state.t_ns), m);
}

void RosbagRecorder::Finish() {
  impl_->bag.close();
  WriteImuSensorYaml(dir_ / "imu0.yaml", calibration_.imu, "IMU (body frame B), written by murk");
  std::string rig = "# murk rig file (docs/hardware.md): topics in murk.bag and their calibration\n";
  rig += "imu: {topic: " + topics_.imu + ", sensor: imu0.yaml}\n";
  std::string cameras;
  for (CameraId id : kCameraIds) {
    const CameraCalibration& c = calibration_.rig[id];
    const int depth = bit_depth_[static_cast<std::size_t>(IndexOf(id))];
    if (!c.enabled || depth == 0) continue;  // a topic the bag does not have would not open
    const std::string file = id == CameraId::kThermal ? "cam1.yaml" : "cam0.yaml";
    WriteCameraSensorYaml(dir_ / file, c, std::string(NameOf(id)) + " camera, written by murk");
    const bool default_depth = depth == (id == CameraId::kThermal ? 16 : 8);
    cameras += "  - {topic: " + (id == CameraId::kThermal ? topics_.thermal : topics_.visible) + ", sensor: " + file +
               (default_depth ? "" : ", bit_depth: " + std::to_string(depth)) + "}\n";
  }
  if (!cameras.empty()) rig += "cameras:\n" + cameras;
  if (impl_->seq_truth > 0) rig += "ground_truth: {topic: " + topics_.ground_truth + "}\n";
  WriteText(dir_ / "rig.yaml", rig);
}

}  // namespace murk::drivers
