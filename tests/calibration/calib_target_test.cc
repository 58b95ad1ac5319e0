// The heated calibration target in simulation (models/worlds/calib_room.xml,
// scenarios/calib_target.yaml): both cameras' images of the board, at half
// resolution as the suite flies, show its tags to murk calibrate's detector,
// the thermal one through its 16-bit stretch to a negative (and none without
// it); without the heat the thermal camera sees no tag at all.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <set>

#include "harness/flight_loop.h"
#include "tests/harness/half_resolution.h"
#include "sim/image_view.h"
#include "calibration/image_set.h"
#include "calibration/target.h"

namespace murk {
namespace {

const std::string kScenario = std::string(MURK_SOURCE_DIR) + "/scenarios/calib_target.yaml";
const std::string kTarget = std::string(MURK_SOURCE_DIR) + "/models/targets/aprilgrid_6x6.yaml";

struct Tags {
  int visible{0}, thermal{0};
  int thermal_positive{0};  // in the thermal image not inverted (warm bright)
};

// The tags found in each camera's image at `time_s` of the flight.
Tags TagsSeenAt(const Scenario& scenario, double time_s) {
  const calibration::Target target = calibration::ReadTarget(kTarget);
  FlightLoop loop(scenario);
  while (loop.time_ns() < ToNanoseconds(time_s) && !loop.done()) loop.Step();
  sim::CameraSystem& cams = *loop.cameras();
  const auto count = [](const calibration::Detection& d) {
    std::set<int> tags;
    for (const int id : d.ids) tags.insert(id / 4);
    return static_cast<int>(tags.size());
  };
  const cv::Mat visible = sim::ViewOf(cams.CaptureVisible(loop.world()).image);
  const cv::Mat thermal = calibration::StretchToGrey8(sim::AsMat(cams.CaptureThermal(loop.world()).image));
  const cv::Mat positive = 255 - thermal;
  return {count(calibration::Detect(target, visible)), count(calibration::Detect(target, thermal)),
          count(calibration::Detect(target, positive))};
}

// The counts of the suite's run: head-on, 2 m from the board (t = 4.6 s),
// the visible image holds all 36 tags and finds 35, the thermal one (45°
// across) holds about 16 whole and finds 12 (9 before the detector grew
// the white, docs/calibration.md); turned by 0.3 rad (t = 7.5 s) 27 and 9.
// The bounds leave a margin below these counts.
TEST(CalibTarget, BothCamerasSeeTheBoardHeadOnAndTurned) {
  const Scenario scenario = LoadScenario(kScenario, HalfResolutionCameras());
  const struct {
    double time_s;
    int visible, thermal;
  } cases[] = {{4.6, 30, 10}, {7.5, 22, 7}};
  for (const auto& c : cases) {
    const Tags seen = TagsSeenAt(scenario, c.time_s);
    std::printf("t = %.1f s: tags found: visible %d, thermal %d (not inverted: %d)\n", c.time_s, seen.visible,
                seen.thermal, seen.thermal_positive);
    EXPECT_GE(seen.visible, c.visible) << "t = " << c.time_s << " s: tags found in the visible image";
    EXPECT_GE(seen.thermal, c.thermal) << "t = " << c.time_s << " s: tags found in the thermal image";
    EXPECT_EQ(seen.thermal_positive, 0) << "t = " << c.time_s << " s: libapriltag decodes black tags on white only";
  }
}

TEST(CalibTarget, AnUnheatedBoardIsInvisibleToTheThermalCamera) {
  Scenario scenario = LoadScenario(kScenario, HalfResolutionCameras());
  for (ThermalMaterial& m : scenario.materials.materials)
    if (m.name == "target_black") m.temperature_c = scenario.materials.Find("target_white").temperature_c;
  const Tags seen = TagsSeenAt(scenario, 4.6);
  EXPECT_GE(seen.visible, 30);
  EXPECT_EQ(seen.thermal, 0);
}

}  // namespace
}  // namespace murk
