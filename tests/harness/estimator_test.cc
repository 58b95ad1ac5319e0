// The filter on short simulated flights, in CI: the mine drift with dust,
// both cameras at half resolution, take-off and the first 10 m (22 s), on
// three seeds, in closed loop (the MPC flies on the estimate) with the
// scenario's calibration errors (each draws its own IMU biases, noise, dust and thermal
// fixed pattern).  Dead reckoning on the IMU alone drifts by metres in that
// time; the bound is 5 % per flight.  Guards the whole chain (renderer →
// cameras → mask → filter → metrics), not only the filter on synthetic
// images, and the filter's consistency: the average position NEES over the
// flights (ANEES, Bar-Shalom et al. 2001, §5.4) must lie in [1, 6] (3, the
// dimension, is ideal).  One flight's time-mean NEES is a single draw of a
// slowly varying random walk and spreads too widely to judge a filter by.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "harness/seed_batch.h"
#include "tests/harness/half_resolution.h"

namespace murk {
namespace {

namespace fs = std::filesystem;

TEST(EstimatorScenario, ShortMineFlightsStayWithinTheirDriftBoundAndTheFilterIsConsistent) {
  const fs::path dir = fs::temp_directory_path() / "murk_estimator_scenario_test";
  fs::remove_all(dir);
  std::vector<std::string> overrides = HalfResolutionCameras();
  overrides.insert(overrides.end(), {"duration_s=22", "output.frames_every_s=0"});
  const std::vector<SeedRun> runs =
      RunSeeds(std::string(MURK_SOURCE_DIR) + "/scenarios/mine_dust.yaml", overrides, {1, 2, 3}, dir.string());
  for (const SeedRun& r : runs) {
    SCOPED_TRACE("seed " + std::to_string(r.seed));
    ASSERT_EQ(r.metrics.status, "ok");
    ASSERT_TRUE(r.metrics.estimator.has_value());
    const EstimatorMetrics& e = *r.metrics.estimator;
    const unsigned long long seed = r.seed;
    // Every figure against the truth is there in a flight.
    for (const EstimatorMetrics::Number* v : {&e.final_position_error_m, &e.max_position_error_m, &e.ate_rmse_m,
                                              &e.distance_m, &e.drift_percent, &e.nees_position_mean,
                                              &e.gravity_error_deg, &e.gyro_bias_error_rad_s,
                                              &e.landmark_pixel_error_p50[0], &e.landmark_pixel_error_p50[1],
                                              &e.landmark_inverse_depth_error_p50})
      ASSERT_TRUE(v->has_value());
    const double distance = *e.distance_m, final_error = *e.final_position_error_m;
    const double px_visible = *e.landmark_pixel_error_p50[0], px_thermal = *e.landmark_pixel_error_p50[1];
    std::printf("seed %llu: distance %.2f m, final error %.3f m (%.2f %%), ATE %.3f m, NEES %.1f, inserted %d visible %d thermal\n",
                seed, distance, final_error, *e.drift_percent, *e.ate_rmse_m, *e.nees_position_mean,
                e.features_inserted_by_camera[0], e.features_inserted_by_camera[1]);
    std::printf("seed %llu: landmarks against their true points: pixel error p50 %.2f visible, %.2f thermal; "
                "|ln(rho/true)| p50 %.3f\n",
                seed, px_visible, px_thermal, *e.landmark_inverse_depth_error_p50);
    EXPECT_FALSE(e.diverged);
    EXPECT_TRUE(r.metrics.safety_events.empty());
    EXPECT_LT(r.metrics.max_excursion_m, 0.3);  // the MPC flies the plan on the estimate
    EXPECT_EQ(e.resets, 0);
    EXPECT_GT(distance, 8.0);
    EXPECT_GT(e.features_inserted_by_camera[1], 25);
    EXPECT_LT(final_error, 0.05 * distance);  // the drift bound: 5 % of the distance
    const fs::path run = dir / ("seed-" + std::to_string(r.seed));
    EXPECT_TRUE(fs::exists(run / "estimate.tum"));
    EXPECT_TRUE(fs::exists(run / "estimator.csv"));
    EXPECT_TRUE(fs::exists(run / "landmarks.csv"));
    // The tracker follows the surface points it was cut from (the scoring's
    // own geometry is tested in landmark_truth_test).
    EXPECT_GT(px_visible, 0.0);
    EXPECT_LT(px_visible, 0.5);
    EXPECT_LT(px_thermal, 2.0);
  }
  const SeedSummary s = SummarizeSeeds(runs);
  ASSERT_TRUE(s.nees_position_average.has_value());
  std::printf("average position NEES over %d flights: %.2f\n", s.runs, *s.nees_position_average);
  EXPECT_GE(*s.nees_position_average, 1.0);
  EXPECT_LE(*s.nees_position_average, 6.0);
  std::ifstream in(dir / "seeds.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(j["summary"]["nees_position_average"].get<double>(), *s.nees_position_average);
  EXPECT_DOUBLE_EQ(j["seeds"][2]["drift_percent"].get<double>(), runs[2].metrics.estimator->drift_percent.value());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace murk
