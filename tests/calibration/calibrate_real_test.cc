// `murk calibrate` on real images: EuRoC's VI-sensor calibration sequence
// (MURK_DATA_DIR/euroc_calib_aprilgrid, 52 stereo pairs of a 6×6 AprilGrid)
// against the dataset's published calibration of the same two cameras
// (euroc_v1_01_micro/mav0/camN/sensor.yaml): fu, fv within 0.5 %, cu, cv
// within 3 px, RMS below 0.4 px, at least as close as OpenCV's
// calibrateCamera on the same detections; the stereo baseline within 2 mm
// of the published T_BS's.  The detector finds the tags whose corners touch
// the grid's squares (a white growth), at the corners the plain image gives.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>

#include "drivers/kalibr_yaml.h"
#include "apps/cli/calibrate_command.h"
#include "calibration/image_set.h"
#include "calibration/target.h"

namespace murk::calibration {
namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(MURK_DATA_DIR) / "euroc_calib_aprilgrid";
const fs::path kPublished = fs::path(MURK_DATA_DIR) / "euroc_v1_01_micro" / "mav0";

fs::path TempOut(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("murk_calibrate_real_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// Sum of the four intrinsics' distances to the published, each in units of
// its bound (0.5 % for fu, fv; 3 px for cu, cv).
double Distance(const nlohmann::json& k, const CameraIntrinsics& ref) {
  return std::abs(k[0].get<double>() / ref.fx - 1) / 0.005 + std::abs(k[1].get<double>() / ref.fy - 1) / 0.005 +
         std::abs(k[2].get<double>() - ref.cx) / 3 + std::abs(k[3].get<double>() - ref.cy) / 3;
}

void ExpectNearPublished(const nlohmann::json& cam, const CameraIntrinsics& ref) {
  const nlohmann::json& k = cam["intrinsics"];
  const std::string name = cam["camera"];
  EXPECT_NEAR(k[0].get<double>() / ref.fx, 1.0, 0.005) << name << " fu";
  EXPECT_NEAR(k[1].get<double>() / ref.fy, 1.0, 0.005) << name << " fv";
  EXPECT_NEAR(k[2].get<double>(), ref.cx, 3.0) << name << " cu";
  EXPECT_NEAR(k[3].get<double>(), ref.cy, 3.0) << name << " cv";
  EXPECT_LT(cam["rms_px"].get<double>(), 0.4) << name;
  EXPECT_GE(cam["views_used"].get<int>(), 40) << name;
  EXPECT_LE(Distance(k, ref), Distance(cam["opencv"]["intrinsics"], ref)) << name << ": OpenCV is closer";
}

int TagCount(const Detection& d) {
  std::set<int> tags;
  for (const int id : d.ids) tags.insert(id / 4);
  return static_cast<int>(tags.size());
}

// EuRoC views in which the plain image's tags and grid squares are one dark
// region for libapriltag: growing the white by a pixel finds many more
// tags (12, 16, 22 tags plain; 25, 29, 32 with growth when this was
// written), and a corner found both ways is the same point.  Before the
// saddle test, 3 corners of the plain images of cam0 lay 3.9–6.4 px off,
// inside a grid square (31.jpg among them).
TEST(CalibrateReal, GrowingTheWhiteFindsTheTagsTouchingTheGridSquares) {
  if (!fs::is_directory(kData)) GTEST_SKIP() << kData << " not found (set MURK_DATA_DIR)";
  const Target target = ReadTarget((kData / "target.yaml").string());
  DetectionParams plain, grown_only;
  plain.apriltag_white_growth_px = {0};
  grown_only.apriltag_white_growth_px = {1};
  for (const char* image : {"24.jpg", "27.jpg", "31.jpg"}) {
    const cv::Mat grey = ReadGrey8((kData / "cam0" / image).string());
    const Detection with_plain = Detect(target, grey, plain), both = Detect(target, grey);
    EXPECT_GE(TagCount(both), TagCount(with_plain) + 5) << image;
    const Detection with_grown = Detect(target, grey, grown_only);
    std::map<int, Eigen::Vector2d> at;
    for (std::size_t i = 0; i < with_plain.size(); ++i) at[with_plain.ids[i]] = with_plain.uv[i];
    int common = 0;
    for (std::size_t i = 0; i < with_grown.size(); ++i) {
      const auto it = at.find(with_grown.ids[i]);
      if (it == at.end()) continue;
      ++common;
      EXPECT_LT((with_grown.uv[i] - it->second).norm(), 0.05) << image << " corner " << with_grown.ids[i];
    }
    EXPECT_GE(common, 8) << image;
  }
}

TEST(CalibrateReal, EurocIntrinsicsMatchThePublishedCalibration) {
  if (!fs::is_directory(kData)) GTEST_SKIP() << kData << " not found (set MURK_DATA_DIR)";
  for (const std::string camera : {"cam0", "cam1"}) {
    CalibrateOptions o;
    o.dataset = kData.string();
    o.cameras = {camera};
    o.target_file = (kData / "target.yaml").string();
    o.out_dir = TempOut(camera).string();
    ASSERT_EQ(CalibrateIntrinsics(o), 0);
    const nlohmann::json j = ReadJson(fs::path(o.out_dir) / "calibration.json");
    const CameraCalibration ref = drivers::ReadCameraSensorYaml((kPublished / camera / "sensor.yaml").string());
    ExpectNearPublished(j, ref.intrinsics);
    // sensor.yaml reads back as murk's own camera.
    const CameraCalibration back = drivers::ReadCameraSensorYaml((fs::path(o.out_dir) / "sensor.yaml").string());
    EXPECT_DOUBLE_EQ(back.intrinsics.fx, j["intrinsics"][0].get<double>());
    EXPECT_EQ(back.intrinsics.width, 752);
    for (const char* file : {"report.html", "residuals.png", "coverage.png", "views.csv", "residuals.csv"})
      EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / file)) << file;
    fs::remove_all(o.out_dir);
  }
}

TEST(CalibrateReal, EurocStereoBaselineMatchesThePublishedCalibration) {
  if (!fs::is_directory(kData)) GTEST_SKIP() << kData << " not found (set MURK_DATA_DIR)";
  CalibrateOptions o;
  o.dataset = kData.string();
  o.cameras = {"cam0", "cam1"};
  o.target_file = (kData / "target.yaml").string();
  o.out_dir = TempOut("stereo").string();
  ASSERT_EQ(CalibrateStereo(o), 0);
  const nlohmann::json j = ReadJson(fs::path(o.out_dir) / "calibration.json");
  const CameraCalibration c0 = drivers::ReadCameraSensorYaml((kPublished / "cam0" / "sensor.yaml").string());
  const CameraCalibration c1 = drivers::ReadCameraSensorYaml((kPublished / "cam1" / "sensor.yaml").string());
  const Eigen::Isometry3d T_ref = c0.mount.T_B_C().inverse() * c1.mount.T_B_C();
  EXPECT_NEAR(j["baseline_m"].get<double>(), T_ref.translation().norm(), 0.002);
  EXPECT_GT(j["baseline_sigma_m"].get<double>(), 0.0);
  ExpectNearPublished(j["cameras"][0], c0.intrinsics);
  ExpectNearPublished(j["cameras"][1], c1.intrinsics);
  // cam1's sensor.yaml holds T_C0_C1 as its T_BS.
  const CameraCalibration back = drivers::ReadCameraSensorYaml((fs::path(o.out_dir) / "cam1" / "sensor.yaml").string());
  EXPECT_NEAR(back.mount.T_B_C().translation().norm(), j["baseline_m"].get<double>(), 1e-9);
  fs::remove_all(o.out_dir);
}

}  // namespace
}  // namespace murk::calibration
