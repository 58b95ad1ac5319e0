// The EuRoC reader and the Kalibr sensor.yaml on small datasets written
// here, and on bad ones: each error names the file and the line or key.
#include "drivers/euroc_dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "drivers/kalibr_yaml.h"
#include "models/params.h"

namespace murk::drivers {
namespace {
namespace fs = std::filesystem;

const char* kCameraYaml = R"(%YAML:1.0
sensor_type: camera
T_BS:
  cols: 4
  rows: 4
  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
         0.0, 0.0, 0.0, 1.0]
rate_hz: 20
resolution: [64, 48]
camera_model: pinhole
intrinsics: [45.8, 45.7, 31.5, 23.5]
distortion_model: radial-tangential
distortion_coefficients: [-0.28, 0.07, 0.0002, 0.00002]
)";

const char* kImuYaml = R"(%YAML:1.0
sensor_type: imu
T_BS:
  cols: 4
  rows: 4
  data: [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
rate_hz: 200
gyroscope_noise_density: 1.6968e-04
gyroscope_random_walk: 1.9393e-05
accelerometer_noise_density: 2.0000e-3
accelerometer_random_walk: 3.0000e-3
)";

class Euroc : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("murk_euroc_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "mav0" / "imu0");
    Write("mav0/imu0/sensor.yaml", kImuYaml);
    std::string imu = "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n";
    for (int k = 0; k < 40; ++k) imu += std::to_string(1000000000LL + 5000000LL * k) + ",0.01,0.02,0.03,9.8,0.1,0.2\n";
    Write("mav0/imu0/data.csv", imu);
    Camera("cam0", 8, {1000000000LL, 1050000000LL, 1100000000LL});
  }
  void TearDown() override { fs::remove_all(root_); }
  void Write(const std::string& rel, const std::string& text) { std::ofstream(root_ / rel) << text; }
  void Camera(const std::string& name, int bits, const std::vector<long long>& stamps) {
    fs::create_directories(root_ / "mav0" / name / "data");
    Write("mav0/" + name + "/sensor.yaml", kCameraYaml);
    std::string csv = "#timestamp [ns],filename\n";
    for (long long t : stamps) {
      csv += std::to_string(t) + "," + std::to_string(t) + ".png\n";
      cv::Mat m(48, 64, bits == 8 ? CV_8UC1 : CV_16UC1, cv::Scalar(bits == 8 ? 100 : 9000));
      cv::imwrite((root_ / "mav0" / name / "data" / (std::to_string(t) + ".png")).string(), m);
    }
    Write("mav0/" + name + "/data.csv", csv);
  }
  std::string ErrorOpening() {
    try {
      EurocDataset d(root_.string());
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  fs::path root_;
};

TEST_F(Euroc, StreamsImuAndImagesInTimeOrderUpToTheLastImage) {
  Camera("cam1", 16, {1025000000LL});
  Camera("cam2", 8, {1000000000LL});  // a second 8-bit camera: not used
  EurocDataset d(root_.string());
  EXPECT_EQ(d.camera_origin(CameraId::kVisible), "cam0");
  EXPECT_EQ(d.camera_origin(CameraId::kThermal), "cam1");
  ASSERT_EQ(d.unused_cameras().size(), 1u);
  EXPECT_EQ(d.unused_cameras()[0], "cam2");
  EXPECT_TRUE(d.calibration().rig.visible.enabled);
  EXPECT_DOUBLE_EQ(d.calibration().imu.accel_random_walk_m_s3_rthz, 3e-3);
  std::int64_t last = -1;
  int imu = 0, visible = 0, thermal = 0;
  while (auto m = d.Next()) {
    const std::int64_t t = std::visit([](const auto& x) { return x.t_ns; }, *m);
    EXPECT_GE(t, last);
    last = t;
    if (const Image* im = std::get_if<Image>(&*m)) {
      (im->camera == CameraId::kThermal ? thermal : visible)++;
      EXPECT_EQ(im->data.size(), 64u * 48u * (im->format == Image::Format::kMono16 ? 2u : 1u));
    } else {
      ++imu;
    }
  }
  EXPECT_EQ(visible, 3);
  EXPECT_EQ(thermal, 1);
  EXPECT_EQ(imu, 21);  // 1.000 … 1.100 s: none after the last image
}

TEST_F(Euroc, TheCameraMountIsTheSensorYamlsTransform) {
  const CameraCalibration c = ReadCameraSensorYaml((root_ / "mav0/cam0/sensor.yaml").string());
  Eigen::Matrix3d R;
  R << 0.0148655429818, -0.999880929698, 0.00414029679422, 0.999557249008, 0.0149672133247, 0.025715529948,
      -0.0257744366974, 0.00375618835797, 0.999660727178;
  const Eigen::Isometry3d T = c.mount.T_B_C();
  EXPECT_LT((T.linear() - R).norm(), 1e-6);
  EXPECT_LT((T.translation() - Eigen::Vector3d(-0.0216401454975, -0.064676986768, 0.00981073058949)).norm(), 1e-12);
  EXPECT_EQ(c.intrinsics.width, 64);
  EXPECT_DOUBLE_EQ(c.intrinsics.fy, 45.7);
  EXPECT_DOUBLE_EQ(c.intrinsics.k1, -0.28);
  EXPECT_DOUBLE_EQ(c.rate_hz, 20.0);
}

// A camera looking exactly along the body's z axis: pitch −90°, where the
// roll/pitch/yaw split is singular; the mount must still be the matrix.
TEST(KalibrMount, AnExactAxisAlignedTransformIsRebuiltExactly) {
  for (const Eigen::Matrix3d& R : {Eigen::Matrix3d((Eigen::Matrix3d() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished()),
                                    Eigen::Matrix3d((Eigen::Matrix3d() << 0, 1, 0, 1, 0, 0, 0, 0, -1).finished()),
                                    Eigen::Matrix3d((Eigen::Matrix3d() << 0, 0, 1, -1, 0, 0, 0, -1, 0).finished())}) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
    const CameraMount m = MountFromTransform(T);
    EXPECT_LT((m.T_B_C().linear() - R).norm(), 1e-12) << R;
    EXPECT_LT((m.T_B_C().translation() - T.translation()).norm(), 1e-15);
  }
}

TEST_F(Euroc, BadDatasetsNameTheFileAndLineOrKey) {
  const std::string imu_csv = (root_ / "mav0/imu0/data.csv").string();
  Write("mav0/imu0/data.csv", "#t\n1000,0,0,0,9.8,0,0\n900,0,0,0,9.8,0,0\n");
  EXPECT_EQ(ErrorOpening(), imu_csv + ":3: time stamps must increase (900 after 1000)");
  Write("mav0/imu0/data.csv", "#t\n1000,0,0,0,9.8,0\n");
  EXPECT_EQ(ErrorOpening(), imu_csv + ":2: expected 7 comma-separated fields");
  SetUp();
  const std::string yaml = (root_ / "mav0/cam0/sensor.yaml").string();
  std::string text = kCameraYaml;
  Write("mav0/cam0/sensor.yaml", text.substr(0, text.find("intrinsics:")));
  EXPECT_EQ(ErrorOpening(), yaml + ": intrinsics: missing");
  Write("mav0/cam0/sensor.yaml", std::string(kCameraYaml).replace(std::string(kCameraYaml).find("radial-tangential"), 17, "fov"));
  EXPECT_EQ(ErrorOpening(), yaml + ":14: distortion_model: 'fov': expected radial-tangential (radtan) or equidistant");
  Write("mav0/cam0/sensor.yaml", std::string(kCameraYaml).replace(std::string(kCameraYaml).find("[64, 48]"), 8, "[64, x]"));
  EXPECT_EQ(ErrorOpening(), yaml + ":11: resolution: expected a number");
  SetUp();
  fs::remove(root_ / "mav0/cam0/data/1050000000.png");
  EXPECT_EQ(ErrorOpening(), (root_ / "mav0/cam0/data.csv").string() + ":3: " +
                                (root_ / "mav0/cam0/data/1050000000.png").string() + ": no such image");
  SetUp();
  fs::remove_all(root_ / "mav0" / "imu0");
  EXPECT_NE(ErrorOpening().find("not an EuRoC ASL dataset"), std::string::npos);
}

TEST_F(Euroc, AnImageOfAnotherDepthIsAnErrorWhenRead) {
  cv::imwrite((root_ / "mav0/cam0/data/1050000000.png").string(), cv::Mat(48, 64, CV_16UC1, cv::Scalar(9000)));
  EurocDataset d(root_.string());
  std::string error;
  try {
    while (d.Next()) {
    }
  } catch (const ConfigError& e) {
    error = e.what();
  }
  EXPECT_EQ(error, (root_ / "mav0/cam0/data/1050000000.png").string() +
                       ": expected a single-channel 8-bit image like the camera's first");
}

// The writer's files read back to the same numbers, bit for bit: a replay
// of a recording runs on exactly the calibration the flight's filter had.
TEST(KalibrYaml, WrittenCalibrationReadsBackExactly) {
  const fs::path dir = fs::temp_directory_path() / "murk_kalibr_write";
  fs::remove_all(dir);
  fs::create_directories(dir);
  CameraCalibration c;
  c.rate_hz = 30.0;
  c.intrinsics = {320, 256, 380.5875, 380.5875 * (1 + 1e-13), 159.05, 128.45, -0.05, 0.01, 1e-4, -2e-5};
  c.mount.position_m = {0.137, -0.028, -0.057};
  c.mount.rotation_rpy_rad = {-0.004, 0.155, -0.005};
  c.mount.time_offset_s = 0.0123;
  // A comment YAML would misread unquoted (": ", quotes, a backslash) reads back.
  WriteCameraSensorYaml((dir / "cam.yaml").string(), c, "cam1, murk calibrate imu: \"T_BS\" \\ # not a comment");
  const CameraCalibration r = ReadCameraSensorYaml((dir / "cam.yaml").string());
  EXPECT_EQ(r.rate_hz, c.rate_hz);
  EXPECT_EQ(r.intrinsics.width, 320);
  EXPECT_EQ(r.intrinsics.fy, c.intrinsics.fy);
  EXPECT_EQ(r.intrinsics.k2, c.intrinsics.k2);
  EXPECT_EQ(r.intrinsics.p2, c.intrinsics.p2);
  EXPECT_EQ(r.mount.position_m, c.mount.position_m);
  EXPECT_EQ(r.mount.rotation_rpy_rad, c.mount.rotation_rpy_rad);
  EXPECT_EQ(r.mount.time_offset_s, c.mount.time_offset_s);
  EXPECT_EQ(r.intrinsics.distortion, DistortionModel::kRadTan);

  // An equidistant (fisheye) camera, as murk calibrate --model equidistant
  // writes it, reads back with its four coefficients.
  CameraCalibration fisheye = c;
  fisheye.intrinsics.distortion = DistortionModel::kEquidistant;
  fisheye.intrinsics.p1 = fisheye.intrinsics.p2 = 0.0;
  fisheye.intrinsics.k3 = -0.052;
  fisheye.intrinsics.k4 = 0.018 / 7.0;
  WriteCameraSensorYaml((dir / "fisheye.yaml").string(), fisheye, "cam0, equidistant");
  const CameraCalibration rf = ReadCameraSensorYaml((dir / "fisheye.yaml").string());
  EXPECT_EQ(rf.intrinsics.distortion, DistortionModel::kEquidistant);
  EXPECT_EQ(rf.intrinsics.Coefficients(), fisheye.intrinsics.Coefficients());
  EXPECT_EQ(rf.intrinsics.p1, 0.0);

  ImuNoiseParams imu;
  imu.gyro_noise_density_rad_s_rthz = 1.0 / 3.0;
  WriteImuSensorYaml((dir / "imu.yaml").string(), imu, "imu0: the believed noise");
  const ImuNoiseParams ri = ReadImuSensorYaml((dir / "imu.yaml").string());
  EXPECT_EQ(ri.gyro_noise_density_rad_s_rthz, imu.gyro_noise_density_rad_s_rthz);
  EXPECT_EQ(ri.accel_random_walk_m_s3_rthz, imu.accel_random_walk_m_s3_rthz);

  // A murk_mount edited away from T_BS is refused, naming the key.
  std::ifstream in(dir / "cam.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream((dir / "edited.yaml").string())
      << text.substr(0, text.find("  rotation_rpy_rad: [")) << "  rotation_rpy_rad: [0.1, 0.155, -0.005]\n";
  try {
    ReadCameraSensorYaml((dir / "edited.yaml").string());
    ADD_FAILURE() << "an inconsistent murk_mount was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("edited.yaml:19: murk_mount: disagrees with T_BS"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace murk::drivers
