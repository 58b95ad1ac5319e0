// murk replay on real data: the first 95 frames of EuRoC V1_01_easy (the
// vehicle stands on the floor), real images and real IMU noise.  The data
// lives outside the repository (MURK_DATA_DIR, CMake cache); without it the
// test is skipped and says so.  With the zero-velocity update (ROVIO gets
// 5.7 mm on this clip); without it the position drifts by 0.12 m and the
// gyro bias stays 2.4 mrad/s off.
#include "harness/replay.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "drivers/euroc_dataset.h"
#include "harness/trajectory_file.h"

namespace murk {
namespace {
namespace fs = std::filesystem;

TEST(EurocReplay, TheRealStaticClipInitialisesWithTheTruthsGravityAndHoldsStill) {
  const fs::path data = fs::path(MURK_DATA_DIR) / "euroc_v1_01_micro";
  if (!fs::is_directory(data)) GTEST_SKIP() << data << " not found (set MURK_DATA_DIR)";
  const fs::path out = fs::temp_directory_path() / "murk_replay_test";
  fs::remove_all(out);
  drivers::EurocDataset dataset(data.string());
  const nlohmann::ordered_json m = RunReplay(
      dataset, data.string(), LoadReplayParams("", {}), out.string());
  std::printf("%s\n", m.dump(1).c_str());
  EXPECT_EQ(m["status"], "ok");
  EXPECT_EQ(m["frames_visible"], 95);
  EXPECT_EQ(m["cameras"]["visible"], "cam0");
  EXPECT_FALSE(m["diverged"].get<bool>());
  EXPECT_LT(m["gravity_error_deg"].get<double>(), 1.0);  // issue 19's bound
  // 20 mm: the 30-ms prior of the time offset (data murk did not record)
  // lets the first frames pull the position by 13 mm before the standstill
  // update engages at 0.7 s (9 mm under the simulated rig's 10 ms); final
  // 10 mm.
  EXPECT_LT(m["max_position_error_m"].get<double>(), 0.02);
  EXPECT_LT(m["gyro_bias_error_rad_s"].get<double>(), 0.002);
  EXPECT_GT(m["features_inserted"].get<int>(), 20);
  for (const char* f : {"estimate.tum", "estimator.csv", "estimator.log", "tracks.csv", "metrics.json", "config.yaml"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::stringstream log;
  log << std::ifstream(out / "estimator.log").rdbuf();
  EXPECT_NE(log.str().find("zero-velocity update engaged"), std::string::npos) << log.str();
  // A second replay into the same folder is refused; nothing is touched.
  drivers::EurocDataset again(data.string());
  EXPECT_THROW(RunReplay(again, data.string(), LoadReplayParams("", {}), out.string()), ConfigError);
  fs::remove_all(out);
}

// A real handheld RealSense walk through a bedroom (MURK_DATA_DIR /
// realsense_handheld_25s: 461 gray 1280×720 frames stamped 40–50 ms late,
// an irregular merged IMU, vendor noise values the rest contradicts), with
// the README's 0.5 s rest.  No ground truth: the filter must hold — no
// reset, no divergence, every frame used, the offset found — and stay in
// the room.  The bound: ROVIO, its stamps corrected by hand, keeps the
// whole 79-s walk of which this is the first 25 s within 2.4 × 3.3 × 1.0 m;
// 3.5 m on every axis leaves the room's long side a margin and fails a
// filter that has lost the scale (believing the accelerometer's vendor
// density, 0.18 m/s²/√Hz, gave 3.6 × 7.2 m and 3 resets).  The same walk
// with the image stamps moved 45 ms earlier must give the same path within
// 0.3 m and an offset 45 ms smaller: the estimate, not luck, carries it.
TEST(RealsenseReplay, TheHandheldWalkHoldsWithoutResetsAndFindsItsTimeOffset) {
  const fs::path data = fs::path(MURK_DATA_DIR) / "realsense_handheld_25s";
  if (!fs::is_directory(data)) GTEST_SKIP() << data << " not found (set MURK_DATA_DIR)";
  const fs::path tmp = fs::temp_directory_path() / "murk_realsense_test";
  fs::remove_all(tmp);
  const ReplayParams params = LoadReplayParams("", {"estimator.ekf.init_duration_s=0.5"});
  drivers::EurocDataset dataset(data.string());
  const nlohmann::ordered_json m = RunReplay(dataset, data.string(), params, (tmp / "as_given").string());
  std::printf("%s\n", m.dump(1).c_str());
  EXPECT_EQ(m["status"], "ok");
  EXPECT_EQ(m["resets"], 0);
  EXPECT_TRUE(m["reset_events"].empty());
  EXPECT_FALSE(m["diverged"].get<bool>());
  EXPECT_EQ(m["frames_visible"], 461);
  EXPECT_EQ(m["frames_skipped_late"], 0);
  const double t_d = m["time_offset_ms_visible"].get<double>();
  EXPECT_GT(t_d, 30.0);
  EXPECT_LT(t_d, 60.0);
  for (int a = 0; a < 3; ++a) EXPECT_LT(m["path"]["extent_m"][a].get<double>(), 3.5) << "axis " << a;
  EXPECT_LT(m["imu_noise_used"]["accelerometer_noise_density"].get<double>(),
            m["imu_noise_calibration"]["accelerometer_noise_density"].get<double>());
  EXPECT_TRUE(fs::is_directory(tmp / "as_given" / "frames"));

  // The hand-corrected copy: cam0's stamps 45 ms earlier, the same images and IMU.
  const fs::path fixed = tmp / "corrected" / "mav0";
  fs::create_directories(fixed / "cam0");
  fs::create_directory_symlink(fs::absolute(data / "mav0" / "imu0"), fixed / "imu0");
  fs::create_directory_symlink(fs::absolute(data / "mav0" / "cam0" / "data"), fixed / "cam0" / "data");
  fs::copy_file(data / "mav0" / "cam0" / "sensor.yaml", fixed / "cam0" / "sensor.yaml");
  {
    std::ifstream in(data / "mav0" / "cam0" / "data.csv");
    std::ofstream out(fixed / "cam0" / "data.csv");
    std::string line;
    std::getline(in, line);
    out << line << "\n";
    while (std::getline(in, line) && !line.empty()) {
      const std::size_t comma = line.find(',');
      out << std::stoll(line.substr(0, comma)) - 45'000'000 << line.substr(comma) << "\n";
    }
  }
  drivers::EurocDataset corrected((tmp / "corrected").string());
  const nlohmann::ordered_json c = RunReplay(corrected, (tmp / "corrected").string(), params, (tmp / "fixed").string());
  EXPECT_EQ(c["resets"], 0);
  EXPECT_NEAR(t_d - c["time_offset_ms_visible"].get<double>(), 45.0, 3.0);
  // Both estimates at the IMU's stamps (the same clock): the largest distance.
  std::map<double, Eigen::Vector3d> fixed_at;
  for (const StampedPose& p : ReadTrajectory((tmp / "fixed" / "estimate.tum").string())) fixed_at[p.t_s] = p.p;
  double worst = 0.0;
  int common = 0;
  for (const StampedPose& p : ReadTrajectory((tmp / "as_given" / "estimate.tum").string()))
    if (const auto it = fixed_at.find(p.t_s); it != fixed_at.end()) {
      worst = std::max(worst, (p.p - it->second).norm());
      ++common;
    }
  std::printf("as given against hand-corrected: %d common stamps, at most %.3f m apart\n", common, worst);
  EXPECT_GT(common, 4000);
  EXPECT_LT(worst, 0.3);
  fs::remove_all(tmp);
}

TEST(EurocReplay, ABadSetNamesTheKey) {
  try {
    LoadReplayParams("", {"estimator.ekf.max_landmark=3"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--set estimator.ekf.max_landmark: estimator.ekf.max_landmark: unknown key"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace murk
