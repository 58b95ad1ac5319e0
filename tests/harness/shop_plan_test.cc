// scenarios/shop_plan.yaml: planning around the machines and flying it
// (issue 6, acceptance 3 and 4).
#include <gtest/gtest.h>

#include <filesystem>

#include "harness/runner.h"

namespace murk {
namespace {

namespace fs = std::filesystem;
const std::string kShop = std::string(MURK_SOURCE_DIR) + "/scenarios/shop_plan.yaml";

TEST(ShopPlan, FliesAroundTheMachinesWithoutTouchingAndNearTheShortestPath) {
  const Scenario scenario = LoadScenario(kShop, {});
  const fs::path out = fs::temp_directory_path() / "murk_shop_plan_test";
  fs::remove_all(out);
  const RunMetrics m = RunScenario(scenario, out.string());
  fs::remove_all(out);
  ASSERT_EQ(m.status, "ok");
  std::printf("collisions %d, min_clearance_m %.3f, tracking_rmse_m %.4f, path_length_ratio %.3f\n",
              m.collisions, m.min_clearance_m.value_or(-1), m.tracking_rmse_m, m.path_length_ratio.value_or(-1));
  EXPECT_EQ(m.collisions, 0);
  ASSERT_TRUE(m.min_clearance_m.has_value());
  EXPECT_GE(*m.min_clearance_m, scenario.params.planning.grid.margin_m);
  EXPECT_LE(m.tracking_rmse_m, 0.10);
  ASSERT_TRUE(m.path_length_ratio.has_value());
  EXPECT_LE(*m.path_length_ratio, 1.15);
  EXPECT_GT(*m.path_length_m, 21.5);  // longer than the straight line: it went around
  EXPECT_TRUE(m.landed);
}

// Unreachable goals fail before any file is written, with the reason.
TEST(ShopPlan, UnreachableGoalsAreConfigErrors) {
  for (const char* goal : {"[7.0, 7.5, 1.5]", "[23.2, 13.2, 1.5]"}) {
    const Scenario scenario = LoadScenario(kShop, {std::string("mission.goal.position_m=") + goal});
    const fs::path out = fs::temp_directory_path() / "murk_shop_plan_unreachable";
    fs::remove_all(out);
    try {
      RunScenario(scenario, out.string());
      ADD_FAILURE() << goal << " was reached";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("planning from (2.00, 7.50, 1.50) to"), std::string::npos) << what;
      EXPECT_TRUE(what.find("inside an obstacle") != std::string::npos ||
                  what.find("walled off") != std::string::npos) << what;
    }
    EXPECT_FALSE(fs::exists(out));
  }
}

}  // namespace
}  // namespace murk
