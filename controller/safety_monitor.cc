#include "controller/safety_monitor.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <utility>

namespace murk::controller {
namespace {

// A duration or a measured value for an event's cause, to 0.01: "2.0", "2.01".
std::string Rounded(double v) { return FormatDouble(std::round(v * 100.0) / 100.0); }
std::string Seconds(std::int64_t ns) { return Rounded(ToSeconds(ns)); }

// The law of HoldCommand for a reference (z_ref, v_z,ref): level attitude,
// collective thrust along the current tilt.
AttitudeThrustCommand VerticalCommand(const VehicleState& estimate, double z_ref_m,
                                      double vz_ref_m_s, const SafetyParams& params,
                                      const VehicleSpec& spec) {
  const double a_z = kGravity_m_s2 + params.hold_kp_z_1_s2 * (z_ref_m - estimate.p_W_B.z()) +
                     params.hold_kd_z_1_s * (vz_ref_m_s - estimate.v_W.z());
  // R_W_B(2,2) = cos φ·cos θ for ZYX Euler angles: the z component of z_B.
  const double tilt_cos = std::max(estimate.q_W_B.toRotationMatrix()(2, 2), 0.5);
  AttitudeThrustCommand cmd;
  cmd.t_ns = estimate.t_ns;
  cmd.thrust_N = std::clamp(spec.mass_kg * a_z / tilt_cos, 0.0, 4.0 * spec.rotor_thrust_max_N);
  return cmd;
}

}  // namespace

const char* ToString(SafetyMode mode) {
  switch (mode) {
    case SafetyMode::kNominal: return "nominal";
    case SafetyMode::kReinitializing: return "reinitializing";
    case SafetyMode::kLanding: return "landing";
  }
  return "unknown";
}

SafetyMonitor::SafetyMonitor(const SafetyParams& params)
    : params_(params),
      landmark_loss_ns_(ToNanoseconds(params.max_landmark_loss_s)),
      recover_hold_ns_(ToNanoseconds(params.recover_hold_s)),
      reinit_timeout_ns_(ToNanoseconds(params.reinit_timeout_s)) {}

SafetyMonitor::Decision SafetyMonitor::Update(const FilterHealth& health) {
  if (!params_.enabled) return {};
  assert(health.t_ns >= last_t_ns_ && "FilterHealth out of time order");
  last_t_ns_ = health.t_ns;
  const std::int64_t t = health.t_ns;
  if (mode_ == SafetyMode::kLanding) return {mode_, false};

  // Idle before the first initialisation; during an attempt, not healthy.
  if (!health.initialized) {
    if (mode_ == SafetyMode::kNominal) {
      armed_ = false;
      return {};
    }
    healthy_ = false;
  } else {
    // The triggers' clocks: the reset count and t_seen start at the first
    // initialised tick.
    const bool new_reset = armed_ && health.resets > resets_;
    resets_ = health.resets;
    if (!armed_ || health.tracked_landmarks > 0) landmarks_seen_ns_ = t;
    armed_ = true;
    const double sigma = health.position_sigma_m, sigma_max = params_.max_position_sigma_m;

    if (mode_ == SafetyMode::kNominal) {
      std::string cause;
      if (new_reset) {
        cause = "filter divergence reset";
      } else if (t - landmarks_seen_ns_ >= landmark_loss_ns_) {
        cause = "no tracked landmark for " + Seconds(t - landmarks_seen_ns_) + " s";
      } else if (!(sigma <= sigma_max)) {
        cause = "position sigma " + Rounded(sigma) + " m > " + FormatDouble(sigma_max) + " m";
      }
      if (cause.empty()) return {};
      trigger_ns_ = t;
      healthy_ = false;
      Transition(t, SafetyMode::kReinitializing, std::move(cause),
                 "hold attitude and altitude, re-initialise the filter");
      return {mode_, true};
    }

    // Re-initialising: recovered after recover_hold_s of continuous health.
    const bool healthy =
        !new_reset && health.tracked_landmarks >= params_.recover_landmarks && sigma < sigma_max;
    if (healthy && !healthy_) healthy_since_ns_ = t;
    healthy_ = healthy;
    if (healthy && t - healthy_since_ns_ >= recover_hold_ns_) {
      Transition(t, SafetyMode::kNominal,
                 "recovered: " + std::to_string(health.tracked_landmarks) + " landmarks for " +
                     Seconds(t - healthy_since_ns_) + " s",
                 "resume the mission");
      return {mode_, false};
    }
  }

  // Not recovered: land once the attempt has run out of time.
  if (t - trigger_ns_ >= reinit_timeout_ns_) {
    Transition(t, SafetyMode::kLanding,
               "re-initialisation did not recover within " +
                   FormatDouble(params_.reinit_timeout_s) + " s",
               "land");
  }
  return {mode_, false};
}

std::vector<SafetyEvent> SafetyMonitor::TakeEvents() { return std::exchange(events_, {}); }

void SafetyMonitor::Transition(std::int64_t t_ns, SafetyMode to, std::string cause,
                               std::string action) {
  events_.push_back({t_ns, mode_, to, std::move(cause), std::move(action)});
  mode_ = to;
}

AttitudeThrustCommand HoldCommand(const VehicleState& estimate, double z_ref_m,
                                  const SafetyParams& params, const VehicleSpec& spec) {
  return VerticalCommand(estimate, z_ref_m, 0.0, params, spec);
}

AttitudeThrustCommand LandCommand(const VehicleState& estimate, double z_start_m,
                                  double t_since_landing_s, const SafetyParams& params,
                                  const VehicleSpec& spec) {
  const double v = params.land_speed_m_s;
  return VerticalCommand(estimate, z_start_m - v * t_since_landing_s, -v, params, spec);
}

}  // namespace murk::controller
