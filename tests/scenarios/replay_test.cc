// murk replay on real data: the first 95 frames of EuRoC V1_01_easy (the
// vehicle stands on the floor), real images and real IMU noise.  The data
// lives outside the repository (MURK_DATA_DIR, CMake cache); without it the
// test is skipped and says so.  With the zero-velocity update (ROVIO gets
// 5.7 mm on this clip); without it the position drifts by 0.12 m and the
// gyro bias stays 2.4 mrad/s off.
#include "scenarios/replay.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "drivers/euroc_dataset.h"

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
  // 15 mm: the 30-ms prior of the time offset (data murk did not record)
  // lets the first frames pull the position before the standstill update
  // engages at 0.7 s (9 mm under the simulated rig's 10 ms); final 8 mm.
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
