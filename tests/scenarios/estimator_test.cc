// The filter on a short simulated flight, in CI: the mine drift with dust,
// both cameras at half resolution, take-off and the first 10 m (22 s).  Dead
// reckoning on the IMU alone drifts by metres in that time; the bound is 5 %.  Guards the whole chain (renderer → cameras → mask → filter →
// metrics), not only the filter on synthetic images.
#include <gtest/gtest.h>

#include <filesystem>

#include "scenarios/runner.h"

namespace murk {
namespace {

namespace fs = std::filesystem;

TEST(EstimatorScenario, ShortMineFlightAtHalfResolutionStaysWithinItsDriftBound) {
  const fs::path dir = fs::temp_directory_path() / "murk_estimator_scenario_test";
  fs::remove_all(dir);
  const Scenario s = LoadScenario(
      std::string(MURK_SOURCE_DIR) + "/scenarios/mine_dust.yaml",
      {"duration_s=22", "output.frames_every_s=0",
       "sensors.visible.intrinsics={width: 322, height: 241, fx: 227.5, fy: 227.5, cx: 160.75, cy: 120.25, "
       "k1: -0.08, k2: 0.02, p1: 0.0, p2: 0.0}",
       "sensors.thermal.intrinsics={width: 320, height: 256, fx: 382.5, fy: 382.5, cx: 159.75, cy: 127.75, "
       "k1: -0.05, k2: 0.0, p1: 0.0, p2: 0.0}"});
  const RunMetrics m = RunScenario(s, dir.string());
  ASSERT_EQ(m.status, "ok");
  ASSERT_TRUE(m.estimator.has_value());
  const EstimatorMetrics& e = *m.estimator;
  std::printf("distance %.2f m, final error %.3f m (%.2f %%), ATE %.3f m, NEES %.1f, inserted %d visible %d thermal\n",
              e.distance_m, e.final_position_error_m, e.drift_percent, e.ate_rmse_m, e.nees_position_mean,
              e.features_inserted_visible, e.features_inserted_thermal);
  std::printf("landmarks against their true points: pixel error p50 %.2f visible, %.2f thermal; |ln(rho/true)| p50 %.3f\n",
              e.landmark_pixel_error_p50_visible, e.landmark_pixel_error_p50_thermal,
              e.landmark_inverse_depth_error_p50);
  EXPECT_FALSE(e.diverged);
  EXPECT_EQ(e.resets, 0);
  EXPECT_GT(e.distance_m, 8.0);
  EXPECT_GT(e.features_inserted_thermal, 25);
  EXPECT_LT(e.final_position_error_m, 0.05 * e.distance_m);  // the drift bound: 5 % of the distance
  EXPECT_TRUE(fs::exists(dir / "estimate.tum"));
  EXPECT_TRUE(fs::exists(dir / "estimator.csv"));
  EXPECT_TRUE(fs::exists(dir / "landmarks.csv"));
  // The tracker follows the surface points it was cut from: medians of 0.23
  // and 1.51 px at half resolution (the scoring's own geometry is tested in
  // landmark_truth_test).
  EXPECT_GT(e.landmark_pixel_error_p50_visible, 0.0);
  EXPECT_LT(e.landmark_pixel_error_p50_visible, 0.5);
  EXPECT_LT(e.landmark_pixel_error_p50_thermal, 2.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace murk
