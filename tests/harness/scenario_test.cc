#include "harness/scenario.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "drivers/kalibr_yaml.h"

namespace murk {
namespace {

namespace fs = std::filesystem;
const std::string kRoot = MURK_SOURCE_DIR;

// Writes a scenario to a temporary file and returns the ConfigError it
// raises, or "" if it loads.
class BadScenario : public ::testing::Test {
 protected:
  std::string Error(const std::string& text, const std::vector<std::string>& overrides = {}) {
    std::ofstream(path_) << text;
    try {
      LoadScenario(path_, overrides);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
  void TearDown() override { fs::remove(path_); }
  // One file per test: ctest runs the tests of this suite in parallel.
  const std::string path_ = (fs::temp_directory_path() /
                             (std::string("murk_") +
                              ::testing::UnitTest::GetInstance()->current_test_info()->name() +
                              ".yaml")).string();
  const std::string head_ = "world:\n  environment: " + kRoot +
                            "/models/worlds/flat_ground.xml\n  vehicle: " + kRoot +
                            "/models/vehicles/m100.yaml\n";
};

TEST_F(BadScenario, AValidOneLoads) { EXPECT_EQ(Error(head_), ""); }

TEST_F(BadScenario, UnknownKey) {
  EXPECT_EQ(Error(head_ + "sensors:\n  imu:\n    rate_hzz: 200\n").substr(0, 60),
            (path_ + ":6: sensors.imu.rate_hzz: unknown key (known here: ").substr(0, 60));
}

TEST_F(BadScenario, WrongType) {
  EXPECT_EQ(Error(head_ + "control:\n  rate_hz: fast\n"),
            path_ + ":5: control.rate_hz: expected a number, got 'fast'");
}

TEST_F(BadScenario, InvalidChoice) {
  EXPECT_EQ(Error(head_ + "control:\n  state_source: gps\n"),
            path_ + ":5: control.state_source: invalid choice 'gps' (choose one of: groundtruth, estimate)");
}

TEST_F(BadScenario, NegativeRate) {
  EXPECT_EQ(Error(head_ + "sensors:\n  imu:\n    rate_hz: -200\n"),
            path_ + ":6: sensors.imu.rate_hz: must be > 0, got -200");
}

TEST_F(BadScenario, RateThatDoesNotDivideThePhysicsRate) {
  EXPECT_EQ(Error(head_ + "sensors:\n  imu:\n    rate_hz: 300\n"),
            path_ + ":6: sensors.imu.rate_hz: 300.0 Hz must divide world.physics_rate_hz (1000.0 Hz)");
}

TEST_F(BadScenario, MissingModelFile) {
  const std::string e = Error(
      "world:\n  environment: nowhere.xml\n  vehicle: " + kRoot + "/models/vehicles/m100.yaml\n");
  EXPECT_EQ(e.substr(0, e.find("file not found") + 14),
            path_ + ":2: world.environment: file not found");
}

TEST_F(BadScenario, BrokenYaml) {
  EXPECT_EQ(Error(head_ + "mission: {waypoints: [\n").substr(0, path_.size() + 21),
            path_ + ":5: YAML syntax error");
}

TEST_F(BadScenario, OverridesAreValidatedAndNamed) {
  EXPECT_EQ(Error(head_, {"sensors.imu.rate_hz=-1"}),
            "--set sensors.imu.rate_hz: sensors.imu.rate_hz: must be > 0, got -1");
  EXPECT_EQ(Error(head_, {"seed=abc"}).substr(0, 22), "--set seed: seed: expe");
  EXPECT_EQ(Error(head_, {"world.vehicle=/nonexistent.yaml"}),
            "--set world.vehicle: world.vehicle: file not found: /nonexistent.yaml");
}

TEST_F(BadScenario, LensThatCannotBeInverted) {
  const std::string rig = "sensors:\n  rig: " + kRoot + "/models/rigs/m100_vis_thermal.yaml\n" +
                          "  visible:\n    intrinsics: {fx: 200, fy: 200, k1: -0.9}\n";
  const std::string e = Error(head_ + rig);
  EXPECT_EQ(e.substr(0, e.find(": intrinsics:")), path_ + ":7: sensors.visible.intrinsics") << e;
}

TEST_F(BadScenario, ClosedLoopNeedsTheFilterAndAStaticStart) {
  const std::string rig = "sensors:\n  rig: " + kRoot + "/models/rigs/m100_vis_thermal.yaml\n";
  EXPECT_EQ(Error(head_ + "control:\n  state_source: estimate\n"),
            path_ + ":5: control.state_source: 'estimate' needs the filter (a camera and estimator.ekf.enabled: true)");
  // The filter initialises on the ground: the idle must cover its static start.
  EXPECT_EQ(Error(head_ + rig + "mission:\n  ground_idle_s: 0.5\n"),
            path_ + ":7: mission.ground_idle_s: 0.5 s is shorter than estimator.ekf.init_duration_s (1.0 s): "
                    "the filter initialises while the vehicle rests on the ground");
  EXPECT_EQ(Error(head_ + rig),
            path_ + ": mission.ground_idle_s: 0.0 s is shorter than estimator.ekf.init_duration_s (1.0 s): "
                    "the filter initialises while the vehicle rests on the ground");
  EXPECT_EQ(Error(head_ + rig + "mission:\n  ground_idle_s: 1.0\ncontrol:\n  state_source: estimate\n"), "");
  EXPECT_EQ(Error(head_ + rig + "mission:\n  ground_idle_s: 1.0\ncontrol:\n  state_source: estimate\n" +
                  "estimator:\n  latency_s: 0.0002\n"),
            path_ + ":11: estimator.latency_s: 0.0002 s is shorter than one physics step (1/world.physics_rate_hz)");
}

TEST_F(BadScenario, WindowThatCanNeverFill) {
  EXPECT_EQ(Error(head_ + "estimator:\n  entropy_mask:\n    thermal: {window_frames: 3, min_candidate_frames: 4}\n"),
            path_ + ":6: estimator.entropy_mask.thermal.min_candidate_frames: 4 frames of a window of 3 can never be reached");
}

TEST_F(BadScenario, PyramidLevelsInTheWrongOrder) {
  EXPECT_EQ(Error(head_ + "estimator:\n  corners: {first_level: 2, last_level: 1}\n"),
            path_ + ":5: estimator.corners.last_level: level 1 is below first_level 2");
  EXPECT_EQ(Error(head_ + "estimator:\n  ekf:\n    patch: {first_level: 2, last_level: 0}\n"),
            path_ + ":6: estimator.ekf.patch.last_level: level 0 is below first_level 2");
}

TEST_F(BadScenario, EventsMustDoSomethingAndNameACamera) {
  EXPECT_EQ(Error(head_ + "events:\n  - {time_s: 1.0}\n"),
            path_ + ":4: events: events[0] does nothing (lights_off, lights_on, ffc, camera_off or camera_on)");
  EXPECT_EQ(Error(head_ + "events:\n  - {time_s: 1.0, camera_off: visible}\n  - {time_s: 2.0, camera_on: visible}\n"), "");
  EXPECT_NE(Error(head_ + "events:\n  - {time_s: 1.0, camera_off: infrared}\n").find("camera_off"), std::string::npos);
}

TEST_F(BadScenario, OverrideOfAScalarDocument) {
  EXPECT_EQ(Error("42\n", {"seed=3"}), path_ + ":1: the top level must be a map of keys");
}

TEST(Scenario, HoverLoadsWithOverridesAndRoundTrips) {
  const Scenario s = LoadScenario(kRoot + "/scenarios/hover.yaml", {"seed=5", "mission.cruise_speed_mps=0.5"});
  EXPECT_EQ(s.params.name, "hover");
  EXPECT_EQ(s.params.seed, 5u);
  EXPECT_DOUBLE_EQ(s.params.mission.cruise_speed_mps, 0.5);
  EXPECT_EQ(s.params.mission.waypoints.size(), 5u);
  EXPECT_NEAR(s.vehicle.ThrustToWeight(), 2.0, 0.1);
  // The effective configuration reads back to the same scenario.
  const std::string path = (fs::temp_directory_path() / "murk_effective.yaml").string();
  std::ofstream(path) << EffectiveConfigYaml(s.params);
  const Scenario back = LoadScenario(path, {});
  EXPECT_EQ(EffectiveConfigYaml(back.params), EffectiveConfigYaml(s.params));
  fs::remove(path);
}

// sensors.calibration: the filter believes a camera as its sensor.yaml says
// (not the truth with calibration_error); its rate and on/off stay the
// scenario's; a file for other images, or none, is refused.
TEST(Scenario, CalibrationFilesReplaceTheBelievedCamera) {
  const std::string base = kRoot + "/scenarios/mine_dust.yaml";
  const Scenario truth = LoadScenario(base, {});
  CameraCalibration file = truth.params.sensors.thermal;
  file.intrinsics.fx = 771.5;
  file.intrinsics.cy = 254.0;
  file.mount.rotation_rpy_rad = Eigen::Vector3d(0.002, 0.148, -0.001);
  file.mount.time_offset_s = 0.0149;
  file.rate_hz = 7.0;  // not the scenario's 30 Hz: ignored
  const std::string path = (fs::temp_directory_path() / "murk_calibration_cam1.yaml").string();
  drivers::WriteCameraSensorYaml(path, file, "test");

  const Scenario s = LoadScenario(base, {"sensors.calibration.thermal=" + path});
  const RigCalibration believed = s.BelievedRig(), scripted = truth.BelievedRig();
  EXPECT_DOUBLE_EQ(believed.thermal.intrinsics.fx, 771.5);
  EXPECT_DOUBLE_EQ(believed.thermal.intrinsics.cy, 254.0);
  EXPECT_LT((believed.thermal.mount.rotation_rpy_rad - file.mount.rotation_rpy_rad).norm(), 1e-12);
  EXPECT_NEAR(believed.thermal.mount.time_offset_s, 0.0149, 1e-15);
  EXPECT_DOUBLE_EQ(believed.thermal.rate_hz, truth.params.sensors.thermal.rate_hz);
  EXPECT_TRUE(believed.thermal.enabled);
  // The visible camera, without a file, keeps mine_dust's scripted errors.
  EXPECT_DOUBLE_EQ(believed.visible.intrinsics.fx, scripted.visible.intrinsics.fx);
  EXPECT_NE(believed.visible.intrinsics.fx, truth.params.sensors.visible.intrinsics.fx);
  // And the simulator's truth is untouched.
  EXPECT_DOUBLE_EQ(s.params.sensors.thermal.intrinsics.fx, truth.params.sensors.thermal.intrinsics.fx);

  // A calibration of the visible camera's images given for the thermal one.
  const std::string visible_path = (fs::temp_directory_path() / "murk_calibration_cam0.yaml").string();
  drivers::WriteCameraSensorYaml(visible_path, truth.params.sensors.visible, "test");
  try {
    LoadScenario(base, {"sensors.calibration.thermal=" + visible_path});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "--set sensors.calibration.thermal: sensors.calibration.thermal: " + visible_path +
                                         " is for 644x482 images, the camera's are 640x512");
  }
  EXPECT_THROW(LoadScenario(base, {"sensors.calibration.visible=/nonexistent/cam0.yaml"}), ConfigError);
  fs::remove(path);
  fs::remove(visible_path);
}

}  // namespace
}  // namespace murk
