// The guidance on scripted filter health: the mode each tick, the height
// it holds (the estimate's when the monitor left nominal), the landing's
// clock, and the command of each mode against the laws it stands for.
#include "controller/guidance.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace murk::controller {
namespace {

VehicleState At(double z, double vz = 0.0) {
  VehicleState s;
  s.p_W_B = Eigen::Vector3d(1.0, 2.0, z);
  s.v_W = Eigen::Vector3d(0.0, 0.0, vz);
  return s;
}

AttitudeThrustCommand Tracking() {
  AttitudeThrustCommand c;
  c.roll_rad = 0.123;  // a mark: the host's tracking law
  c.thrust_N = 30.0;
  return c;
}

bool IsTracking(const AttitudeThrustCommand& c) { return c.roll_rad == 0.123 && c.thrust_N == 30.0; }

// One tick of the script: time, the filter's health, its height.
struct Tick {
  double t_s;
  int tracked;
  double sigma_m;
  int resets;
  double z_m;
  SafetyMode mode;        // expected after the tick
  bool reinit;            // expected request
  double hold_z_m;        // expected held height (NaN: not yet)
};

TEST(Guidance, FollowsTheMonitorsModesAndHoldsTheHeightItLeftNominalAt) {
  const SafetyParams params;  // loss 2 s, σ 2 m, timeout 6 s, recover 4 landmarks for 1 s
  const VehicleSpec vehicle;
  Guidance g(params, vehicle);
  const std::vector<Tick> script = {
      {0.0, 20, 0.1, 0, 1.50, SafetyMode::kNominal, false, NAN},
      {1.0, 20, 0.1, 0, 1.52, SafetyMode::kNominal, false, NAN},
      {1.1, 20, 0.1, 1, 1.55, SafetyMode::kReinitializing, true, 1.55},  // a reset: hold here
      {1.2, 0, 0.5, 1, 1.70, SafetyMode::kReinitializing, false, 1.55},  // the height moves, the hold not
      {2.0, 5, 0.5, 1, 1.60, SafetyMode::kReinitializing, false, 1.55},
      {3.0, 5, 0.5, 1, 1.58, SafetyMode::kNominal, false, 1.55},       // healthy for 1 s: back
      {4.0, 0, 0.5, 1, 1.40, SafetyMode::kNominal, false, 1.55},
      {6.0, 0, 0.5, 1, 1.30, SafetyMode::kReinitializing, true, 1.30},  // 2 s without landmarks
      {12.0, 0, 3.0, 1, 1.20, SafetyMode::kLanding, false, 1.30},     // not recovered in 6 s: land
      {13.0, 30, 0.1, 1, 1.00, SafetyMode::kLanding, false, 1.30},    // landing is final
  };
  for (const Tick& k : script) {
    SCOPED_TRACE("t = " + std::to_string(k.t_s));
    const std::int64_t t = ToNanoseconds(k.t_s);
    const VehicleState s = At(k.z_m);
    const SafetyMonitor::Decision d = g.Update({t, true, k.tracked, k.sigma_m, k.resets}, s);
    EXPECT_EQ(d.mode, k.mode);
    EXPECT_EQ(g.mode(), k.mode);
    EXPECT_EQ(d.request_reinit, k.reinit);
    if (!std::isnan(k.hold_z_m)) {
      EXPECT_DOUBLE_EQ(g.hold_z_m(), k.hold_z_m);
    }
    const AttitudeThrustCommand c = g.Command(t, s, Tracking);
    switch (k.mode) {
      case SafetyMode::kNominal:
        EXPECT_TRUE(IsTracking(c));
        break;
      case SafetyMode::kReinitializing: {
        const AttitudeThrustCommand want = HoldCommand(s, g.hold_z_m(), params, vehicle);
        EXPECT_EQ(c.thrust_N, want.thrust_N);
        EXPECT_EQ(c.roll_rad, want.roll_rad);
        break;
      }
      case SafetyMode::kLanding: {
        // Timed from the tick the landing began (t = 12 s).
        const AttitudeThrustCommand want = LandCommand(s, g.hold_z_m(), k.t_s - 12.0, params, vehicle);
        EXPECT_EQ(c.thrust_N, want.thrust_N);
        EXPECT_FALSE(IsTracking(c));
        break;
      }
    }
  }
  EXPECT_EQ(g.TakeEvents().size(), 4u);  // two triggers, one recovery, one landing
}

TEST(Guidance, AMonitorThatIsOffAlwaysTracks) {
  SafetyParams params;
  params.enabled = false;
  Guidance g(params, VehicleSpec{});
  const SafetyMonitor::Decision d = g.Update({ToNanoseconds(5.0), true, 0, 10.0, 3}, At(1.0));
  EXPECT_EQ(d.mode, SafetyMode::kNominal);
  EXPECT_TRUE(IsTracking(g.Command(ToNanoseconds(5.0), At(1.0), Tracking)));
}

TEST(Guidance, SpinsUpLevelToItsShareOfTheWeightOverTheIdle) {
  VehicleSpec vehicle;
  const Guidance g(SafetyParams{}, vehicle);
  const double weight = vehicle.mass_kg * kGravity_m_s2;
  EXPECT_EQ(g.SpinUp(0.0, 4.0).thrust_N, 0.0);
  EXPECT_DOUBLE_EQ(g.SpinUp(1.0, 4.0).thrust_N, 0.25 * Guidance::kSpinUpThrustShare * weight);
  EXPECT_DOUBLE_EQ(g.SpinUp(9.0, 4.0).thrust_N, Guidance::kSpinUpThrustShare * weight);
  EXPECT_EQ(g.SpinUp(2.0, 4.0).roll_rad, 0.0);
  EXPECT_EQ(g.SpinUp(2.0, 4.0).pitch_rad, 0.0);
}

}  // namespace
}  // namespace murk::controller
