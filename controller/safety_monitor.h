// The safety monitor between the filter and the position controller: it
// watches the filter's health at each control tick (100 Hz) and decides the
// flight mode, and two control laws fly the modes the MPC does not.
//
// The controller folder never includes estimator headers, so the monitor
// reads a plain FilterHealth that the flight loop fills from the filter.
//
// State machine (t: the tick's time; t_trig: the tick that left kNominal):
//
//   from             condition                                   to               request_reinit
//   kNominal         trigger (below)                             kReinitializing  true, this tick
//   kReinitializing  healthy for recover_hold_s continuously     kNominal         false
//   kReinitializing  not recovered and t − t_trig ≥ reinit_timeout_s
//                                                                kLanding         false
//   kLanding         (final)                                     kLanding         false
//
// A trigger is any of, on an initialised tick (an event names the first):
//   - a divergence reset: `resets` grew since the previous tick;
//   - landmark loss: t − t_seen ≥ max_landmark_loss_s, with t_seen the last
//     tick with tracked_landmarks > 0 (the first initialised tick if none);
//   - σ_p = position_sigma_m > max_position_sigma_m, or NaN.
// Healthy: initialised, no new reset, tracked_landmarks ≥ recover_landmarks
// and σ_p < max_position_sigma_m.  Recovery is checked before the timeout, so
// a recovery on the timeout tick still resumes the mission.
//
// While re-initialising the flight loop holds attitude and altitude
// (HoldCommand) and re-initialises the filter once, on the request tick.  A
// further trigger during the attempt neither restarts the timeout nor
// requests another re-initialisation; it breaks the healthy run (a reset) or
// is unhealthy by itself (loss, σ_p).  There is no separate hold-without-an-
// attempt mode: every trigger starts an attempt, so such a mode would never
// be entered.
//
// Before the filter's first initialisation (on the ground, before static
// init) the monitor is idle in kNominal; the landmark clock and the reset
// count start at the first initialised tick (again after an uninitialised
// tick in kNominal).  An uninitialised tick during
// an attempt (the flight loop may rebuild the filter) is simply not healthy.
// Disabled (enabled false): always kNominal, never an event.
//
// Every transition is recorded as a SafetyEvent with a human cause and the
// action the flight loop takes.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "models/messages.h"
#include "models/params.h"
#include "models/vehicle_spec.h"

namespace murk::controller {

/// The `control.safety` section.
struct SafetyParams {
  bool enabled{true};
  double max_landmark_loss_s{2.0};   // no tracked landmark in any camera this long → trigger
  double max_position_sigma_m{2.0};  // σ_p above this → trigger; recovery needs σ_p below it
  double reinit_timeout_s{6.0};      // an attempt must recover within this of its trigger, else land
  int recover_landmarks{4};          // recovered: at least this many tracked landmarks …
  double recover_hold_s{1.0};        // … continuously for this long, with σ_p below the bound
  double hold_kp_z_1_s2{2.0};        // altitude hold: position gain
  double hold_kd_z_1_s{2.5};         // altitude hold: velocity gain
  double land_speed_m_s{0.3};        // descent rate when landing

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled);
    v("max_landmark_loss_s", max_landmark_loss_s, Positive());
    v("max_position_sigma_m", max_position_sigma_m, Positive());
    v("reinit_timeout_s", reinit_timeout_s, Positive());
    v("recover_landmarks", recover_landmarks, InRange(1, 200));
    v("recover_hold_s", recover_hold_s, NonNegative());
    v("hold_kp_z_1_s2", hold_kp_z_1_s2, Positive());
    v("hold_kd_z_1_s", hold_kd_z_1_s, NonNegative());
    v("land_speed_m_s", land_speed_m_s, Positive());
  }
};

/// The filter's health at one control tick, filled by the flight loop.
struct FilterHealth {
  std::int64_t t_ns{0};
  bool initialized{false};      // false: before static init; the monitor is idle
  int tracked_landmarks{0};     // updated by the latest processed frame(s), all cameras
  double position_sigma_m{0.0}; // σ_p: sqrt of the largest diagonal entry of the position covariance
  int resets{0};                // the filter's cumulative divergence-reset count
};

enum class SafetyMode { kNominal, kReinitializing, kLanding };

/// "nominal", "reinitializing", "landing".
const char* ToString(SafetyMode mode);

/// One transition: at t_ns, from → to, because of `cause`; `action` is what
/// the flight loop does about it.
struct SafetyEvent {
  std::int64_t t_ns{0};
  SafetyMode from{SafetyMode::kNominal};
  SafetyMode to{SafetyMode::kNominal};
  std::string cause;   // e.g. "position sigma 2.3 m > 2.0 m"
  std::string action;  // e.g. "hold attitude and altitude, re-initialise the filter"
};

/// The state machine of the file comment.  Feed it every control tick, in
/// time order.
class SafetyMonitor {
 public:
  explicit SafetyMonitor(const SafetyParams& params);

  struct Decision {
    SafetyMode mode{SafetyMode::kNominal};
    bool request_reinit{false};  // re-initialise the filter now: one tick per attempt
  };
  Decision Update(const FilterHealth& health);

  SafetyMode mode() const { return mode_; }
  /// The transitions since the last call, oldest first.
  std::vector<SafetyEvent> TakeEvents();

 private:
  void Transition(std::int64_t t_ns, SafetyMode to, std::string cause, std::string action);

  SafetyParams params_;
  std::int64_t landmark_loss_ns_, recover_hold_ns_, reinit_timeout_ns_;
  // Mutable state between ticks.
  SafetyMode mode_{SafetyMode::kNominal};
  bool armed_{false};                 // an initialised tick has been seen (clocks running)
  std::int64_t last_t_ns_{std::numeric_limits<std::int64_t>::min()};  // time order (debug)
  std::int64_t landmarks_seen_ns_{0}; // t_seen of the file comment
  int resets_{0};                     // at the previous initialised tick
  std::int64_t trigger_ns_{0};        // t_trig of the current attempt
  bool healthy_{false};               // the previous tick was healthy …
  std::int64_t healthy_since_ns_{0};  // … continuously since this tick
  std::vector<SafetyEvent> events_;
};

/// Level attitude and altitude hold on the estimate: roll = pitch = 0, yaw
/// rate 0 and collective thrust
///   T = m·(g + k_p·(z_ref − z) + k_d·(v_z,ref − v_z)) / max(cos φ·cos θ, ½),
///   clamped to [0, 4·rotor_thrust_max_N],
/// with v_z,ref = 0, z, v_z (m, m/s, of B in W) and φ, θ (ZYX Euler) from
/// the estimate, k_p = hold_kp_z_1_s2, k_d = hold_kd_z_1_s.  Dividing by the
/// tilt cosine (floored at ½, as the MPC does) keeps the vertical component
/// m·(g + …) while the autopilot levels the vehicle.  z_ref_m: the estimated
/// height latched by the caller on the tick the monitor left kNominal.
AttitudeThrustCommand HoldCommand(const VehicleState& estimate, double z_ref_m,
                                  const SafetyParams& params, const VehicleSpec& spec);

/// Landing: the law of HoldCommand with a descending reference
///   z_ref = z_start_m − land_speed_m_s·t_since_landing_s,  v_z,ref = −land_speed_m_s,
/// a pure function of the time since the monitor entered kLanding, so the
/// caller integrates nothing.  z_start_m: the altitude reference in force
/// when landing began (the hold's z_ref, so the reference does not jump).
/// After touchdown z_ref keeps sinking and the thrust falls to 0.
AttitudeThrustCommand LandCommand(const VehicleState& estimate, double z_start_m,
                                  double t_since_landing_s, const SafetyParams& params,
                                  const VehicleSpec& spec);

}  // namespace murk::controller
