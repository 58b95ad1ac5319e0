// scenarios/figure8.yaml: the linear MPC against the PID baseline on a
// figure-8 at 2 m/s (issue 6, acceptance 2).
#include <gtest/gtest.h>

#include <filesystem>

#include "harness/runner.h"

namespace murk {
namespace {

namespace fs = std::filesystem;
const std::string kFigure8 = std::string(MURK_SOURCE_DIR) + "/scenarios/figure8.yaml";

RunMetrics Fly(const std::string& controller) {
  const fs::path out = fs::temp_directory_path() / ("murk_figure8_test_" + controller);
  fs::remove_all(out);
  const RunMetrics m = RunScenario(LoadScenario(kFigure8, {"control.controller=" + controller}), out.string());
  fs::remove_all(out);
  return m;
}

TEST(Figure8, MpcTracksWithinTenCentimetresAndBeatsThePidByThirtyPercent) {
  const RunMetrics mpc = Fly("mpc"), pid = Fly("pid");
  ASSERT_EQ(mpc.status, "ok");
  ASSERT_EQ(pid.status, "ok");
  std::printf("tracking_rmse_m: mpc %.4f, pid %.4f\n", mpc.tracking_rmse_m, pid.tracking_rmse_m);
  EXPECT_LE(mpc.tracking_rmse_m, 0.10);
  EXPECT_LE(mpc.tracking_rmse_m, 0.7 * pid.tracking_rmse_m);
  EXPECT_TRUE(mpc.landed);
  EXPECT_GT(mpc.max_tilt_deg, 3.0);  // it flew the figure
  ASSERT_TRUE(mpc.mpc_fallbacks.has_value());
  EXPECT_EQ(*mpc.mpc_fallbacks, 0);
  EXPECT_FALSE(pid.mpc_ms_p99.has_value());
}

}  // namespace
}  // namespace murk
