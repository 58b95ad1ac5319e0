#include "harness/runner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <sstream>

namespace murk {
namespace {

namespace fs = std::filesystem;
const std::string kHover = std::string(MURK_SOURCE_DIR) + "/scenarios/hover.yaml";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Runner : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("murk_runner_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(Runner, HoverTracksWithinTenCentimetresAndLandsUpright) {
  const RunMetrics m = RunScenario(LoadScenario(kHover, {}), (dir_ / "a").string());
  EXPECT_EQ(m.status, "ok");
  EXPECT_LE(m.tracking_rmse_m, 0.10);
  EXPECT_TRUE(m.landed);
  EXPECT_LT(m.final_tilt_deg, 2.0);
  EXPECT_GT(m.max_tilt_deg, 0.5);  // it did fly the square
  EXPECT_LT(m.max_tilt_deg, 20.0);
  for (const char* f : {"config.yaml", "groundtruth.csv", "groundtruth.tum", "imu.csv", "metrics.json"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "a" / f)) << f;
  // 200 Hz IMU and ground truth over the whole run, plus a header line.
  const std::string imu = Slurp(dir_ / "a" / "imu.csv");
  const auto lines = std::count(imu.begin(), imu.end(), '\n');
  EXPECT_NEAR(static_cast<double>(lines - 1), m.sim_duration_s * 200.0, 1.0);
  EXPECT_EQ(imu.rfind("#timestamp [ns],w_RS_S_x [rad s^-1]", 0), 0u);
}

TEST_F(Runner, SameSeedIsByteIdenticalOtherSeedDiffers) {
  RunScenario(LoadScenario(kHover, {}), (dir_ / "a").string());
  RunScenario(LoadScenario(kHover, {}), (dir_ / "b").string());
  RunScenario(LoadScenario(kHover, {"seed=2"}), (dir_ / "c").string());
  EXPECT_EQ(Slurp(dir_ / "a" / "groundtruth.csv"), Slurp(dir_ / "b" / "groundtruth.csv"));
  EXPECT_EQ(Slurp(dir_ / "a" / "imu.csv"), Slurp(dir_ / "b" / "imu.csv"));
  EXPECT_NE(Slurp(dir_ / "a" / "imu.csv"), Slurp(dir_ / "c" / "imu.csv"));
}

TEST_F(Runner, RefusesAnExistingFolderAndLeavesNothingBehind) {
  fs::create_directories(dir_ / "a");
  std::ofstream(dir_ / "a" / "keep.txt") << "mine";
  EXPECT_THROW(RunScenario(LoadScenario(kHover, {}), (dir_ / "a").string()), ConfigError);
  EXPECT_EQ(Slurp(dir_ / "a" / "keep.txt"), "mine");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

}  // namespace
}  // namespace murk

namespace murk {
namespace {

TEST_F(Runner, CameraScenarioWritesFramesVideoAndCounts) {
  const std::string mine = std::string(MURK_SOURCE_DIR) + "/scenarios/mine_dust.yaml";
  const RunMetrics m = RunScenario(
      LoadScenario(mine, {"duration_s=1", "output.video=true", "output.frames_every_s=0.5"}),
      (dir_ / "a").string());
  EXPECT_EQ(m.status, "ok");
  EXPECT_EQ(m.visible_frames, 20);  // 20 Hz for 1 s
  EXPECT_EQ(m.thermal_frames, 30);  // 30 Hz
  for (const char* f : {"frames/visible_0000.000.png", "frames/visible_0000.500.png",
                        "frames/thermal_0000.000.png", "frames/thermal_0000.500.png"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "a" / f)) << f;
  cv::VideoCapture video((dir_ / "a" / "video.mp4").string());
  ASSERT_TRUE(video.isOpened());
  // output.video_rate_hz 10 of the visible 20 Hz, H.264 (browsers play
  // it), at output.video_scale 0.75 of visible | thermal, and the strip.
  EXPECT_EQ(static_cast<int>(video.get(cv::CAP_PROP_FRAME_COUNT)), 10);
  EXPECT_EQ(static_cast<int>(video.get(cv::CAP_PROP_FOURCC)), cv::VideoWriter::fourcc('a', 'v', 'c', '1'));
  cv::Mat frame;
  ASSERT_TRUE(video.read(frame));
  const CameraRig rig = LoadScenario(mine, {}).rig();
  const int height = rig.visible.intrinsics.height;
  const int width = rig.visible.intrinsics.width + rig.thermal.intrinsics.width * height / rig.thermal.intrinsics.height;
  EXPECT_NEAR(frame.cols, 0.75 * width, 2.0);
  EXPECT_NEAR(frame.rows, 0.75 * height + 28, 2.0);
}

}  // namespace
}  // namespace murk

namespace murk {
namespace {

// The thread count changes where the work runs, never the flight: a short
// half-resolution mine flight with dust, a visible dropout and a thermal FFC
// (work queued in the cameras' lanes) gives byte-identical files on 1 and 2
// threads.  (estimator.csv holds per-frame CPU times and is not compared.)
TEST_F(Runner, OneAndTwoThreadsGiveTheSameFlight) {
  const std::string mine = std::string(MURK_SOURCE_DIR) + "/scenarios/mine_dust.yaml";
  const std::vector<std::string> overrides = {
      "duration_s=7", "output.frames_every_s=1",
      "events=[{time_s: 3.0, camera_off: visible}, {time_s: 4.0, ffc: true}, {time_s: 5.0, camera_on: visible}]",
      "sensors.visible.intrinsics={width: 322, height: 241, fx: 227.5, fy: 227.5, cx: 160.75, cy: 120.25, "
      "k1: -0.08, k2: 0.02, p1: 0.0, p2: 0.0}",
      "sensors.thermal.intrinsics={width: 320, height: 256, fx: 382.5, fy: 382.5, cx: 159.75, cy: 127.75, "
      "k1: -0.05, k2: 0.0, p1: 0.0, p2: 0.0}"};
  const Scenario scenario = LoadScenario(mine, overrides);
  const RunMetrics one = RunScenario(scenario, (dir_ / "one").string(), nullptr, nullptr, 1);
  const RunMetrics two = RunScenario(scenario, (dir_ / "two").string(), nullptr, nullptr, 2);
  ASSERT_EQ(one.status, "ok");
  ASSERT_EQ(two.status, "ok");
  EXPECT_EQ(one.visible_frames, 100);  // 140 at 20 Hz, less the 2 s dropout
  EXPECT_EQ(two.visible_frames, one.visible_frames);
  EXPECT_EQ(two.thermal_frames, one.thermal_frames);
  EXPECT_GT(one.thermal_frozen_frames, 0);  // the FFC froze the thermal output
  EXPECT_EQ(two.thermal_frozen_frames, one.thermal_frozen_frames);
  EXPECT_GT(two.cpu.thermal_render_s, 0.0);  // the lanes' CPU is counted
  EXPECT_GT(two.cpu.visible_formation_s, 0.0);
  const std::string estimate = Slurp(dir_ / "one" / "estimate.tum");
  EXPECT_GT(std::count(estimate.begin(), estimate.end(), '\n'), 500);  // the filter ran for seconds
  for (const char* f : {"estimate.tum", "groundtruth.csv", "imu.csv", "control.csv", "landmarks.csv",
                        "estimator.log", "frames/visible_0002.000.png", "frames/thermal_0006.000.png"})
    EXPECT_EQ(Slurp(dir_ / "one" / f), Slurp(dir_ / "two" / f)) << f;
}

}  // namespace
}  // namespace murk
