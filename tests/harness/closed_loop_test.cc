// The closed loop's failure path on a short flight, in CI: mine_dust_blind
// blinds both cameras for 15 s at t = 20 s (half resolution).  The filter
// loses every landmark; the safety monitor must hold attitude and altitude,
// ask for an in-air re-initialisation, and land when that fails, and the
// run must say so (status, safety_events, estimator.log), with no collision
// and no fly-away.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "harness/runner.h"
#include "tests/harness/half_resolution.h"

namespace murk {
namespace {

namespace fs = std::filesystem;

TEST(ClosedLoop, BlindCamerasMakeTheMonitorHoldReinitialiseAndLand) {
  const fs::path dir = fs::temp_directory_path() / "murk_closed_loop_test";
  fs::remove_all(dir);
  std::vector<std::string> overrides = HalfResolutionCameras();
  overrides.push_back("output.frames_every_s=0");
  const Scenario scenario = LoadScenario(std::string(MURK_SOURCE_DIR) + "/scenarios/mine_dust_blind.yaml", overrides);
  const RunMetrics m = RunScenario(scenario, dir.string(), nullptr, nullptr, 2);

  EXPECT_EQ(m.status, "emergency_landing");
  EXPECT_FALSE(m.landed);  // not the mission's landing
  EXPECT_EQ(m.collisions, 0);
  EXPECT_LT(m.max_excursion_m, 1.5);  // held, then came down: no fly-away
  ASSERT_EQ(m.safety_events.size(), 2u);
  // Blind at 20 s: the loss bound (2 s) after the last tracked frame.
  EXPECT_GT(m.safety_events[0].time_s, 21.5);
  EXPECT_LT(m.safety_events[0].time_s, 23.0);
  EXPECT_NE(m.safety_events[0].cause.find("no tracked landmark"), std::string::npos);
  EXPECT_NE(m.safety_events[0].action.find("re-initialise"), std::string::npos);
  // The cameras come back only at 35 s: the attempt times out and it lands.
  EXPECT_NEAR(m.safety_events[1].time_s - m.safety_events[0].time_s, scenario.params.control.safety.reinit_timeout_s,
              0.011);
  EXPECT_EQ(m.safety_events[1].action, "land");
  EXPECT_LT(m.sim_duration_s, 36.0);  // the run ends after the touch-down

  std::ifstream in(dir / "metrics.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["state_source"], "estimate");
  EXPECT_EQ(j["status"], "emergency_landing");
  ASSERT_EQ(j["safety_events"].size(), 2u);
  EXPECT_EQ(j["safety_events"][1]["action"], "land");
  std::stringstream log;
  log << std::ifstream(dir / "estimator.log").rdbuf();
  EXPECT_NE(log.str().find("safety monitor: nominal -> reinitializing"), std::string::npos);
  EXPECT_NE(log.str().find("in-air re-initialisation"), std::string::npos);
  EXPECT_NE(log.str().find("safety monitor: reinitializing -> landing"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace murk
