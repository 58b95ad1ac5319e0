// ROS1 bags: what RosbagRecorder writes, RosbagSource reads back
// bit-identically; bad bags and rig files are one-line ConfigErrors naming
// the rig file, line and key.
#include "drivers/rosbag_source.h"

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "drivers/rosbag_recorder.h"
#include "models/params.h"

namespace murk::drivers {
namespace {
namespace fs = std::filesystem;

SensorCalibration Calibration() {
  SensorCalibration c;
  c.imu.rate_hz = 200.0;
  c.imu.gyro_noise_density_rad_s_rthz = 1.6968e-4;
  for (CameraId id : kCameraIds) {
    CameraCalibration& cam = id == CameraId::kThermal ? c.rig.thermal : c.rig.visible;
    cam.enabled = true;
    cam.rate_hz = id == CameraId::kThermal ? 9.0 : 20.0;
    cam.intrinsics.width = id == CameraId::kThermal ? 40 : 32;
    cam.intrinsics.height = id == CameraId::kThermal ? 32 : 24;
    cam.intrinsics.fx = cam.intrinsics.fy = 30.1;
    cam.intrinsics.cx = 15.5;
    cam.intrinsics.cy = 11.5;
    cam.intrinsics.k1 = -0.28;
    cam.mount.time_offset_s = id == CameraId::kThermal ? 0.012 : 0.0;
  }
  return c;
}

Image RandomImage(std::mt19937& rng, CameraId id, std::int64_t t_ns, const SensorCalibration& c) {
  Image im;
  im.t_ns = t_ns;
  im.camera = id;
  const bool wide = id == CameraId::kThermal;
  im.format = wide ? Image::Format::kMono16 : Image::Format::kMono8;
  im.width = c.rig[id].intrinsics.width;
  im.height = c.rig[id].intrinsics.height;
  im.bit_depth = wide ? 14 : 8;  // murk's thermal camera
  im.data.resize(static_cast<std::size_t>(im.width * im.height * (wide ? 2 : 1)));
  for (auto& b : im.data) b = static_cast<std::uint8_t>(rng());
  return im;
}

bool SameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0; }

class Rosbag : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("murk_rosbag_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const std::string& rel, const std::string& text) { std::ofstream(dir_ / rel) << text; }
  std::string ErrorOpening(const std::string& bag = "murk.bag", const std::string& rig = "rig.yaml") {
    try {
      RosbagSource s((dir_ / bag).string(), (dir_ / rig).string());
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

// A recording: IMU at 200 Hz from t = 0 (a bag's record time is never 0),
// visible at 20 Hz, thermal at 10 Hz on IMU stamps (so the IMU-first rule
// matters), truth at 100 Hz; doubles down to subnormals.
std::vector<SensorMessage> RecordAll(const fs::path& dir, std::vector<GroundTruthSample>* truth) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  const SensorCalibration c = Calibration();
  std::vector<SensorMessage> sent;
  RosbagRecorder rec(dir, c);
  for (int k = 0; k < 100; ++k) {
    const std::int64_t t = 5000000LL * k;
    sent.push_back(ImuSample{t, Eigen::Vector3d(u(rng), u(rng), 1e-300 * u(rng)), Eigen::Vector3d(u(rng), u(rng), u(rng))});
    if (k % 20 == 0) sent.push_back(RandomImage(rng, CameraId::kThermal, t, c));  // same stamp as the IMU
    if (k % 10 == 3) sent.push_back(RandomImage(rng, CameraId::kVisible, t + 1234, c));
    if (k % 2 == 0) {
      GroundTruthSample g;
      g.state.t_ns = t;
      g.state.p_W_B = Eigen::Vector3d(u(rng), u(rng), u(rng));
      g.state.q_W_B = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized());
      g.state.v_W = Eigen::Vector3d(u(rng), u(rng), u(rng));
      g.state.omega_B = Eigen::Vector3d(u(rng), u(rng), u(rng));
      truth->push_back(g);
      rec.AddGroundTruth(g);
    }
  }
  for (const SensorMessage& m : sent) rec.Add(m);
  rec.Finish();
  return sent;
}

TEST_F(Rosbag, RoundTripIsBitIdentical) {
  std::vector<GroundTruthSample> truth;
  const std::vector<SensorMessage> sent = RecordAll(dir_, &truth);
  for (const char* f : {"murk.bag", "rig.yaml", "imu0.yaml", "cam0.yaml", "cam1.yaml"}) EXPECT_TRUE(fs::exists(dir_ / f)) << f;

  RosbagSource source((dir_ / "murk.bag").string(), (dir_ / "rig.yaml").string());
  EXPECT_EQ(source.camera_origin(CameraId::kVisible), "/camera/image_raw");
  EXPECT_EQ(source.camera_origin(CameraId::kThermal), "/flir_boson/image_raw");
  const SensorCalibration c = Calibration(), &r = source.calibration();
  EXPECT_EQ(r.imu.rate_hz, c.imu.rate_hz);
  EXPECT_EQ(r.imu.gyro_noise_density_rad_s_rthz, c.imu.gyro_noise_density_rad_s_rthz);
  for (CameraId id : kCameraIds) {
    EXPECT_TRUE(r.rig[id].enabled);
    EXPECT_EQ(r.rig[id].intrinsics.width, c.rig[id].intrinsics.width);
    EXPECT_EQ(r.rig[id].intrinsics.fx, c.rig[id].intrinsics.fx);
    EXPECT_EQ(r.rig[id].intrinsics.k1, c.rig[id].intrinsics.k1);
    EXPECT_EQ(r.rig[id].mount.time_offset_s, c.rig[id].mount.time_offset_s);
  }

  std::size_t n = 0;
  int images = 0;
  for (auto m = source.Next(); m; m = source.Next(), ++n) {
    ASSERT_LT(n, sent.size());
    ASSERT_EQ(m->index(), sent[n].index()) << "message " << n << " at " << StampOf(*m);
    EXPECT_EQ(StampOf(*m), StampOf(sent[n]));
    if (const ImuSample* s = std::get_if<ImuSample>(&*m)) {
      const ImuSample& e = std::get<ImuSample>(sent[n]);
      EXPECT_TRUE(SameBits(s->omega_B, e.omega_B) && SameBits(s->f_B, e.f_B)) << "IMU sample " << n;
    } else {
      const Image& a = std::get<Image>(*m);
      const Image& e = std::get<Image>(sent[n]);
      ++images;
      EXPECT_EQ(a.camera, e.camera);
      EXPECT_EQ(a.format, e.format);
      EXPECT_EQ(a.width, e.width);
      EXPECT_EQ(a.height, e.height);
      EXPECT_EQ(a.bit_depth, e.bit_depth);
      EXPECT_TRUE(a.data == e.data) << "image " << n;
    }
  }
  EXPECT_EQ(n, sent.size());
  EXPECT_EQ(images, 15);

  const auto& gt = source.ground_truth();
  ASSERT_EQ(gt.size(), truth.size());
  for (std::size_t k = 0; k < gt.size(); ++k) {
    EXPECT_EQ(gt[k].state.t_ns, truth[k].state.t_ns);
    EXPECT_TRUE(SameBits(gt[k].state.p_W_B, truth[k].state.p_W_B) && SameBits(gt[k].state.v_W, truth[k].state.v_W) &&
                SameBits(gt[k].state.omega_B, truth[k].state.omega_B) &&
                gt[k].state.q_W_B.coeffs() == truth[k].state.q_W_B.coeffs())
        << "truth " << k;
  }
}

// A bag written directly, for inputs the recorder never makes.
class BadBag : public Rosbag {
 protected:
  void SetUp() override {
    Rosbag::SetUp();
    std::vector<GroundTruthSample> truth;
    RecordAll(dir_, &truth);  // the sensor files
  }
  void WriteBag(const std::vector<std::int64_t>& imu_stamps, const std::string& encoding) {
    rosbag::Bag bag((dir_ / "bad.bag").string(), rosbag::bagmode::Write);
    for (std::int64_t t : imu_stamps) {
      sensor_msgs::Imu m;
      m.header.stamp.fromNSec(static_cast<std::uint64_t>(t));
      bag.write("/imu", ros::Time(1, 0), m);
    }
    sensor_msgs::Image im;
    im.header.stamp.fromNSec(1000);
    im.width = 32;
    im.height = 24;
    im.encoding = encoding;
    im.step = 32 * 3;
    im.data.resize(32 * 24 * 3);
    bag.write("/cam", ros::Time(1, 0), im);
  }
};

TEST_F(BadBag, UnknownTopicNamesRigFileLineAndKey) {
  WriteBag({1, 2, 3}, "mono8");
  Write("bad.yaml", "imu: {topic: /imu, sensor: imu0.yaml}\ncameras:\n  - {topic: /camera/left, sensor: cam0.yaml}\n");
  const std::string e = ErrorOpening("bad.bag", "bad.yaml");
  EXPECT_NE(e.find("bad.yaml:3: cameras[0].topic: '/camera/left' is not in"), std::string::npos) << e;
  EXPECT_NE(e.find("(its topics: /cam, /imu)"), std::string::npos) << e;
  Write("bad.yaml", "imu: {topic: /cam, sensor: imu0.yaml}\n");
  const std::string t = ErrorOpening("bad.bag", "bad.yaml");
  EXPECT_NE(t.find("bad.yaml:1: imu.topic: '/cam' in "), std::string::npos) << t;
  EXPECT_NE(t.find("is sensor_msgs/Image, expected sensor_msgs/Imu"), std::string::npos) << t;
}

TEST_F(BadBag, WrongEncodingNamesTheCamera) {
  WriteBag({1, 2, 3}, "rgb8");
  Write("bad.yaml", "imu: {topic: /imu, sensor: imu0.yaml}\ncameras:\n  - {topic: /cam, sensor: cam0.yaml}\n");
  const std::string e = ErrorOpening("bad.bag", "bad.yaml");
  EXPECT_NE(e.find("bad.yaml:3: cameras[0].topic: '/cam' in "), std::string::npos) << e;
  EXPECT_NE(e.find("message 1 (stamp 1000 ns): encoding 'rgb8': expected mono8 (visible) or mono16 (thermal)"),
            std::string::npos)
      << e;
}

TEST_F(BadBag, ImageSizeMustMatchTheSensorYaml) {
  WriteBag({1, 2, 3}, "mono8");
  Write("bad.yaml", "imu: {topic: /imu, sensor: imu0.yaml}\ncameras:\n  - {topic: /cam, sensor: cam1.yaml}\n");
  const std::string e = ErrorOpening("bad.bag", "bad.yaml");
  EXPECT_NE(e.find("bad.yaml:3: cameras[0].topic: "), std::string::npos) << e;
  EXPECT_NE(e.find("32×24 pixels, but " + (dir_ / "cam1.yaml").string() + " says resolution 40×32"), std::string::npos) << e;
}

TEST_F(BadBag, StampsMustIncreasePerTopic) {
  WriteBag({1000, 3000, 2000}, "mono8");
  Write("bad.yaml", "imu: {topic: /imu, sensor: imu0.yaml}\n");
  const std::string e = ErrorOpening("bad.bag", "bad.yaml");
  EXPECT_NE(e.find("bad.yaml:1: imu.topic: '/imu' in "), std::string::npos) << e;
  EXPECT_NE(e.find("message 3 (stamp 2000 ns): stamps must increase (it follows 3000 ns)"), std::string::npos) << e;
}

TEST_F(BadBag, MissingOrUnknownRigKeys) {
  WriteBag({1, 2, 3}, "mono8");
  Write("bad.yaml", "imu: {topic: /imu}\n");
  EXPECT_EQ(ErrorOpening("bad.bag", "bad.yaml"), (dir_ / "bad.yaml").string() + ":1: imu.sensor: missing");
  Write("bad.yaml", "cameras: []\n");
  EXPECT_EQ(ErrorOpening("bad.bag", "bad.yaml"), (dir_ / "bad.yaml").string() + ": imu: missing");
  Write("bad.yaml", "imu: {topic: /imu, sensor: imu0.yaml}\nground_truth: {topic: /gt, frame: world}\n");
  EXPECT_EQ(ErrorOpening("bad.bag", "bad.yaml"), (dir_ / "bad.yaml").string() + ":2: ground_truth.frame: unknown key");
  Write("bad.yaml", "imu: {topic: /imu, sensor: nope.yaml}\n");
  EXPECT_EQ(ErrorOpening("bad.bag", "bad.yaml"),
            (dir_ / "bad.yaml").string() + ":1: imu.sensor: file not found: " + (dir_ / "nope.yaml").string());
}

TEST_F(BadBag, NotABag) {
  Write("bad.bag", "not a bag\n");
  const std::string e = ErrorOpening("bad.bag", "rig.yaml");
  EXPECT_NE(e.find((dir_ / "bad.bag").string() + ": not a ROS1 bag"), std::string::npos) << e;
}

}  // namespace
}  // namespace murk::drivers
