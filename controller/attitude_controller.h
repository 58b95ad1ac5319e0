// The simulated vehicle's autopilot inner loop: it takes the M100's command
// interface (roll, pitch, yaw rate, collective thrust) and returns rotor
// thrusts, as DJI's autopilot does on the real vehicle.
//
// Attitude loop (P on the rotation error, in B):
//   q_des = R_z(ψ_sp)·R_y(θ_cmd)·R_x(φ_cmd),   ψ_sp integrates the yaw-rate command
//   e     = 2·sign(w)·vec(q⁻¹ ⊗ q_des)
//   ω_des = K_att ⊙ e + R_W_Bᵀ·(0, 0, ψ̇_cmd)
// Rate loop (P, with gyroscopic compensation):
//   τ = J·(K_rate ⊙ (ω_des − ω)) + ω × J·ω
// With the defaults the closed-loop roll/pitch response is first-order-like
// with τ ≈ 0.3 s, as identified on a real M100 (docs/vehicle.md).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "controller/mixer.h"
#include "models/geometry.h"
#include "models/params.h"
#include "models/messages.h"
#include "models/vehicle_spec.h"

namespace murk::controller {

struct AttitudeControlParams {
  double rate_hz{500.0};
  Eigen::Vector3d attitude_gain_1_s{3.3, 3.3, 2.0};
  Eigen::Vector3d rate_gain_1_s{12.0, 12.0, 6.0};
  double max_yaw_lead_rad{0.5};  // |ψ_sp − ψ| bound (anti wind-up)

  template <class V>
  void Visit(V& v) {
    v("rate_hz", rate_hz, Positive());
    v("attitude_gain_1_s", attitude_gain_1_s, NonNegative());
    v("rate_gain_1_s", rate_gain_1_s, NonNegative());
    v("max_yaw_lead_rad", max_yaw_lead_rad, Positive());
  }
};

class AttitudeController {
 public:
  AttitudeController(const AttitudeControlParams& params, const VehicleSpec& spec);

  /// Rotor thrusts for `cmd` at `state`, advancing the yaw set-point by dt_s.
  RotorThrusts Update(const AttitudeThrustCommand& cmd, const VehicleState& state, double dt_s);

  /// Restarts the yaw set-point at the current yaw (e.g. at arming).
  void Reset(const VehicleState& state);

 private:
  AttitudeControlParams params_;
  Eigen::Vector3d inertia_kg_m2_;
  Mixer mixer_;
  double yaw_setpoint_rad_{0.0};
};

}  // namespace murk::controller
