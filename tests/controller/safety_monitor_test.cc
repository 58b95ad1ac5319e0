#include "controller/safety_monitor.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "models/config.h"

namespace murk::controller {
namespace {

constexpr std::int64_t kTickNs = 10'000'000;  // the 100 Hz control tick

std::int64_t Ns(double t_s) { return ToNanoseconds(t_s); }

// A filter in good health at t_s: initialised, 6 landmarks, σ_p = 0.3 m.
FilterHealth Healthy(double t_s, int resets = 0) { return {Ns(t_s), true, 6, 0.3, resets}; }

// Feeds `health` with its time moved over [from_s, to_s) at 100 Hz; expects
// `mode` and no re-initialisation request on every tick.
void Feed(SafetyMonitor& monitor, FilterHealth health, double from_s, double to_s,
          SafetyMode mode) {
  for (std::int64_t t = Ns(from_s); t < Ns(to_s); t += kTickNs) {
    health.t_ns = t;
    const SafetyMonitor::Decision d = monitor.Update(health);
    ASSERT_EQ(d.mode, mode) << "at t = " << ToSeconds(t) << " s";
    ASSERT_FALSE(d.request_reinit) << "at t = " << ToSeconds(t) << " s";
  }
}

// One tick that must move the monitor to `to`, with the one event saying
// so; it requests a re-initialisation iff it starts an attempt.
void ExpectTransition(SafetyMonitor& monitor, const FilterHealth& health, SafetyMode to,
                      const std::string& cause, const std::string& action) {
  const SafetyMode from = monitor.mode();
  const SafetyMonitor::Decision d = monitor.Update(health);
  EXPECT_EQ(d.mode, to);
  EXPECT_EQ(monitor.mode(), to);
  EXPECT_EQ(d.request_reinit, to == SafetyMode::kReinitializing);
  const std::vector<SafetyEvent> events = monitor.TakeEvents();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].t_ns, health.t_ns);
  EXPECT_EQ(events[0].from, from);
  EXPECT_EQ(events[0].to, to);
  EXPECT_EQ(events[0].cause, cause);
  EXPECT_EQ(events[0].action, action);
}

void ExpectTrigger(SafetyMonitor& monitor, const FilterHealth& health, const std::string& cause) {
  ExpectTransition(monitor, health, SafetyMode::kReinitializing, cause,
                   "hold attitude and altitude, re-initialise the filter");
}

// Flies healthy until t_s and triggers there with a new reset.
SafetyMonitor TriggeredAt(double t_s) {
  SafetyMonitor monitor{SafetyParams{}};
  Feed(monitor, Healthy(0.0), 0.0, t_s, SafetyMode::kNominal);
  ExpectTrigger(monitor, Healthy(t_s, 1), "filter divergence reset");
  return monitor;
}

TEST(SafetyMonitor, NamesItsModes) {
  EXPECT_STREQ(ToString(SafetyMode::kNominal), "nominal");
  EXPECT_STREQ(ToString(SafetyMode::kReinitializing), "reinitializing");
  EXPECT_STREQ(ToString(SafetyMode::kLanding), "landing");
}

TEST(SafetyMonitor, ResetTriggersOneReinitialisation) {
  SafetyMonitor monitor = TriggeredAt(1.0);
  EXPECT_EQ(monitor.mode(), SafetyMode::kReinitializing);
  // The attempt goes on without a second request, the reset count unchanged.
  Feed(monitor, FilterHealth{0, true, 0, 0.3, 1}, 1.01, 3.0, SafetyMode::kReinitializing);
  EXPECT_TRUE(monitor.TakeEvents().empty());
}

TEST(SafetyMonitor, ResetsBeforeInitialisationAreTheBaseline) {
  SafetyMonitor monitor{SafetyParams{}};
  Feed(monitor, FilterHealth{0, false, 0, 9.0, 3}, 0.0, 1.0, SafetyMode::kNominal);
  Feed(monitor, Healthy(0.0, 3), 1.0, 2.0, SafetyMode::kNominal);
  EXPECT_TRUE(monitor.TakeEvents().empty());
}

TEST(SafetyMonitor, LandmarkLossTriggersAfterTheBound) {
  SafetyMonitor monitor{SafetyParams{}};
  Feed(monitor, Healthy(0.0), 0.0, 1.0, SafetyMode::kNominal);
  // The last tick with a landmark is 0.99 s: the loss reaches 2.0 s at 2.99 s.
  Feed(monitor, FilterHealth{0, true, 0, 0.3, 0}, 1.0, 2.99, SafetyMode::kNominal);
  ExpectTrigger(monitor, {Ns(2.99), true, 0, 0.3, 0}, "no tracked landmark for 2.0 s");
}

TEST(SafetyMonitor, LandmarkClockStartsAtInitialisation) {
  SafetyMonitor monitor{SafetyParams{}};
  const FilterHealth blind{0, false, 0, 0.3, 0};
  Feed(monitor, blind, 0.0, 5.0, SafetyMode::kNominal);
  // Initialised at 5 s without ever tracking a landmark: triggered at 7 s.
  FilterHealth initialised = blind;
  initialised.initialized = true;
  Feed(monitor, initialised, 5.0, 7.0, SafetyMode::kNominal);
  initialised.t_ns = Ns(7.0);
  ExpectTrigger(monitor, initialised, "no tracked landmark for 2.0 s");
}

TEST(SafetyMonitor, PositionSigmaAboveTheBoundTriggers) {
  SafetyMonitor monitor{SafetyParams{}};
  // At the bound is not above it.
  Feed(monitor, FilterHealth{0, true, 6, 2.0, 0}, 0.0, 1.0, SafetyMode::kNominal);
  ExpectTrigger(monitor, {Ns(1.0), true, 6, 2.3, 0}, "position sigma 2.3 m > 2.0 m");
}

TEST(SafetyMonitor, NonFiniteSigmaTriggers) {
  SafetyMonitor monitor{SafetyParams{}};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const SafetyMonitor::Decision d = monitor.Update({Ns(0.0), true, 6, nan, 0});
  EXPECT_EQ(d.mode, SafetyMode::kReinitializing);
  EXPECT_TRUE(d.request_reinit);
}

TEST(SafetyMonitor, RecoversAfterExactlyTheHoldTime) {
  SafetyMonitor monitor = TriggeredAt(1.0);
  // Unhealthy for 0.5 s, then 5 landmarks from 1.5 s: nominal at 2.5 s.
  Feed(monitor, FilterHealth{0, true, 2, 0.3, 1}, 1.01, 1.5, SafetyMode::kReinitializing);
  const FilterHealth good{0, true, 5, 0.3, 1};
  Feed(monitor, good, 1.5, 2.5, SafetyMode::kReinitializing);
  ExpectTransition(monitor, {Ns(2.5), true, 5, 0.3, 1}, SafetyMode::kNominal,
                   "recovered: 5 landmarks for 1.0 s", "resume the mission");
  Feed(monitor, good, 2.51, 10.0, SafetyMode::kNominal);
}

TEST(SafetyMonitor, RecoveryNeedsAnUnbrokenHold) {
  SafetyMonitor monitor = TriggeredAt(1.0);
  const FilterHealth good{0, true, 5, 0.3, 1};
  Feed(monitor, good, 1.01, 1.8, SafetyMode::kReinitializing);
  // One tick with σ_p at the bound, one with too few landmarks, one
  // uninitialised tick and one new reset: each restarts the hold.
  for (const FilterHealth& bad : {FilterHealth{Ns(1.8), true, 5, 2.0, 1},
                                  FilterHealth{Ns(2.6), true, 3, 0.3, 1},
                                  FilterHealth{Ns(3.4), false, 5, 0.3, 1},
                                  FilterHealth{Ns(4.2), true, 5, 0.3, 2}}) {
    const double t_s = ToSeconds(bad.t_ns);
    EXPECT_EQ(monitor.Update(bad).mode, SafetyMode::kReinitializing);
    Feed(monitor, FilterHealth{0, true, 5, 0.3, bad.resets}, t_s + 0.01, t_s + 0.8,
         SafetyMode::kReinitializing);
  }
  // Healthy from 4.21 s: nominal at 5.21 s.
  Feed(monitor, FilterHealth{0, true, 5, 0.3, 2}, 5.0, 5.21, SafetyMode::kReinitializing);
  EXPECT_EQ(monitor.Update({Ns(5.21), true, 5, 0.3, 2}).mode, SafetyMode::kNominal);
}

TEST(SafetyMonitor, LandsWhenNotRecoveredWithinTheTimeout) {
  SafetyMonitor monitor = TriggeredAt(1.0);
  Feed(monitor, FilterHealth{0, true, 1, 0.3, 1}, 1.01, 7.0, SafetyMode::kReinitializing);
  ExpectTransition(monitor, {Ns(7.0), true, 1, 0.3, 1}, SafetyMode::kLanding,
                   "re-initialisation did not recover within 6.0 s", "land");
}

TEST(SafetyMonitor, LandingIsFinal) {
  SafetyMonitor monitor = TriggeredAt(1.0);
  Feed(monitor, FilterHealth{0, false, 0, 0.3, 1}, 1.01, 7.0, SafetyMode::kReinitializing);
  ExpectTransition(monitor, {Ns(7.0), false, 0, 0.3, 1}, SafetyMode::kLanding,
                   "re-initialisation did not recover within 6.0 s", "land");
  // Perfect health, and new triggers, change nothing.
  Feed(monitor, Healthy(0.0, 1), 7.01, 12.0, SafetyMode::kLanding);
  Feed(monitor, FilterHealth{0, true, 0, 5.0, 4}, 12.0, 20.0, SafetyMode::kLanding);
  EXPECT_EQ(monitor.mode(), SafetyMode::kLanding);
  EXPECT_TRUE(monitor.TakeEvents().empty());
}

TEST(SafetyMonitor, SecondTriggerDoesNotRestartTheTimeout) {
  SafetyMonitor monitor = TriggeredAt(1.0);
  Feed(monitor, FilterHealth{0, true, 6, 3.0, 1}, 1.01, 4.0, SafetyMode::kReinitializing);
  // A further reset and a landmark loss: no new request, no event.
  Feed(monitor, FilterHealth{0, true, 0, 3.0, 2}, 4.0, 7.0, SafetyMode::kReinitializing);
  EXPECT_TRUE(monitor.TakeEvents().empty());
  EXPECT_EQ(monitor.Update({Ns(7.0), true, 0, 3.0, 2}).mode, SafetyMode::kLanding);
}

TEST(SafetyMonitor, EachAttemptRequestsItsOwnReinitialisation) {
  SafetyMonitor monitor = TriggeredAt(1.0);
  Feed(monitor, Healthy(0.0, 1), 1.01, 2.01, SafetyMode::kReinitializing);
  ExpectTransition(monitor, Healthy(2.01, 1), SafetyMode::kNominal,
                   "recovered: 6 landmarks for 1.0 s", "resume the mission");
  // A second attempt, with its own timeout from its own trigger at 5 s.
  Feed(monitor, Healthy(0.0, 1), 2.02, 5.0, SafetyMode::kNominal);
  ExpectTrigger(monitor, {Ns(5.0), true, 6, 2.5, 1}, "position sigma 2.5 m > 2.0 m");
  Feed(monitor, FilterHealth{0, true, 6, 2.5, 1}, 5.01, 11.0, SafetyMode::kReinitializing);
  EXPECT_EQ(monitor.Update({Ns(11.0), true, 6, 2.5, 1}).mode, SafetyMode::kLanding);
}

TEST(SafetyMonitor, IdleUntilTheFilterIsInitialised) {
  SafetyMonitor monitor{SafetyParams{}};
  for (int resets = 0; resets < 100; ++resets) {
    const SafetyMonitor::Decision d =
        monitor.Update({resets * 10 * kTickNs, false, 0, 50.0, resets});
    EXPECT_EQ(d.mode, SafetyMode::kNominal);
    EXPECT_FALSE(d.request_reinit);
  }
  EXPECT_TRUE(monitor.TakeEvents().empty());
}

TEST(SafetyMonitor, DisabledNeverLeavesNominal) {
  SafetyParams params;
  params.enabled = false;
  SafetyMonitor monitor(params);
  Feed(monitor, Healthy(0.0), 0.0, 1.0, SafetyMode::kNominal);
  Feed(monitor, FilterHealth{0, true, 0, 0.3, 0}, 1.0, 5.0, SafetyMode::kNominal);  // loss
  Feed(monitor, FilterHealth{0, true, 6, 9.0, 0}, 5.0, 6.0, SafetyMode::kNominal);  // σ_p
  for (int resets = 1; resets < 10; ++resets) {
    EXPECT_EQ(monitor.Update(Healthy(6.0 + 0.01 * resets, resets)).mode, SafetyMode::kNominal);
  }
  Feed(monitor, FilterHealth{0, true, 0, 9.0, 9}, 6.1, 20.0, SafetyMode::kNominal);
  EXPECT_EQ(monitor.mode(), SafetyMode::kNominal);
  EXPECT_TRUE(monitor.TakeEvents().empty());
}

TEST(SafetyParams, ReadsTheSectionAndChecksItsFields) {
  ConfigDocument doc;
  doc.file = "test.yaml";
  doc.root = YAML::Load("enabled: false\nrecover_landmarks: 6\nland_speed_m_s: 0.5\n");
  SafetyParams params;
  ConfigReader::Read(doc, params);
  EXPECT_FALSE(params.enabled);
  EXPECT_EQ(params.recover_landmarks, 6);
  EXPECT_EQ(params.land_speed_m_s, 0.5);
  EXPECT_EQ(params.reinit_timeout_s, 6.0);  // the default stays
  for (const char* bad : {"reinit_timeout_s: 0", "recover_landmarks: 0", "hold_kp_z: 2"}) {
    doc.root = YAML::Load(bad);
    SafetyParams rejected;
    EXPECT_THROW(ConfigReader::Read(doc, rejected), ConfigError) << bad;
  }
}

// The control laws against their closed forms, on the default (M100) spec.
VehicleState Estimate(double z_m, double vz_m_s, double roll_rad = 0.0, double pitch_rad = 0.0) {
  VehicleState s;
  s.t_ns = Ns(3.0);
  s.p_W_B = {1.0, -2.0, z_m};
  s.v_W = {0.5, 0.2, vz_m_s};
  s.q_W_B = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX());
  return s;
}

void ExpectLevel(const AttitudeThrustCommand& cmd) {
  EXPECT_EQ(cmd.t_ns, Ns(3.0));
  EXPECT_EQ(cmd.roll_rad, 0.0);
  EXPECT_EQ(cmd.pitch_rad, 0.0);
  EXPECT_EQ(cmd.yaw_rate_rad_s, 0.0);
}

TEST(HoldCommand, HoversLevelAtTheReference) {
  const SafetyParams params;
  const VehicleSpec spec;
  const AttitudeThrustCommand cmd = HoldCommand(Estimate(2.0, 0.0), 2.0, params, spec);
  ExpectLevel(cmd);
  EXPECT_NEAR(cmd.thrust_N, spec.mass_kg * kGravity_m_s2, 1e-12);
}

TEST(HoldCommand, PushesTowardsTheReference) {
  const SafetyParams params;
  const VehicleSpec spec;
  const double m = spec.mass_kg, g = kGravity_m_s2;
  // Below: T = m·(g + k_p·0.5); above: T = m·(g − k_p·0.5); rising: T = m·(g − k_d·0.4).
  const AttitudeThrustCommand below = HoldCommand(Estimate(1.5, 0.0), 2.0, params, spec);
  ExpectLevel(below);
  EXPECT_NEAR(below.thrust_N, m * (g + params.hold_kp_z_1_s2 * 0.5), 1e-12);
  EXPECT_GT(below.thrust_N, m * g);
  EXPECT_NEAR(HoldCommand(Estimate(2.5, 0.0), 2.0, params, spec).thrust_N,
              m * (g - params.hold_kp_z_1_s2 * 0.5), 1e-12);
  EXPECT_NEAR(HoldCommand(Estimate(2.0, 0.4), 2.0, params, spec).thrust_N,
              m * (g - params.hold_kd_z_1_s * 0.4), 1e-12);
}

TEST(HoldCommand, CompensatesTheTilt) {
  const SafetyParams params;
  const VehicleSpec spec;
  const AttitudeThrustCommand cmd = HoldCommand(Estimate(2.0, 0.0, 0.2, -0.1), 2.0, params, spec);
  ExpectLevel(cmd);
  EXPECT_NEAR(cmd.thrust_N, spec.mass_kg * kGravity_m_s2 / (std::cos(0.2) * std::cos(-0.1)), 1e-9);
  // Beyond 60° the division stops at cos = ½.
  EXPECT_NEAR(HoldCommand(Estimate(2.0, 0.0, 1.4, 0.0), 2.0, params, spec).thrust_N,
              2.0 * spec.mass_kg * kGravity_m_s2, 1e-9);
}

TEST(HoldCommand, ClampsToTheVehiclesThrustRange) {
  const SafetyParams params;
  const VehicleSpec spec;
  EXPECT_EQ(HoldCommand(Estimate(-50.0, 0.0), 2.0, params, spec).thrust_N,
            4.0 * spec.rotor_thrust_max_N);
  EXPECT_EQ(HoldCommand(Estimate(50.0, 0.0), 2.0, params, spec).thrust_N, 0.0);
  EXPECT_EQ(HoldCommand(Estimate(2.0, 0.0, 2.0, 1.0), 2.0, params, spec).thrust_N,
            std::min(2.0 * spec.mass_kg * kGravity_m_s2, 4.0 * spec.rotor_thrust_max_N));
}

TEST(LandCommand, TracksTheDescentWithHoverThrust) {
  const SafetyParams params;
  const VehicleSpec spec;
  const double v = params.land_speed_m_s;
  // On the descending reference at its speed the law asks for m·g.
  for (double t : {0.0, 1.0, 4.0}) {
    const AttitudeThrustCommand cmd = LandCommand(Estimate(3.0 - v * t, -v), 3.0, t, params, spec);
    ExpectLevel(cmd);
    EXPECT_NEAR(cmd.thrust_N, spec.mass_kg * kGravity_m_s2, 1e-12) << "t = " << t;
  }
  // At rest at the start it asks to sink: T = m·(g − k_d·v).
  EXPECT_NEAR(LandCommand(Estimate(3.0, 0.0), 3.0, 0.0, params, spec).thrust_N,
              spec.mass_kg * (kGravity_m_s2 - params.hold_kd_z_1_s * v), 1e-12);
  // Standing on the ground long after the reference passed it: no thrust.
  EXPECT_EQ(LandCommand(Estimate(0.0, 0.0), 3.0, 60.0, params, spec).thrust_N, 0.0);
}

}  // namespace
}  // namespace murk::controller
