#include "controller/attitude_controller.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace murk::controller {

namespace {
double WrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }
}  // namespace

AttitudeController::AttitudeController(const AttitudeControlParams& params,
                                       const VehicleSpec& spec)
    : params_(params), inertia_kg_m2_(spec.inertia_kg_m2), mixer_(spec) {}

void AttitudeController::Reset(const VehicleState& state) { yaw_setpoint_rad_ = YawOf(state.q_W_B); }

RotorThrusts AttitudeController::Update(const AttitudeThrustCommand& cmd,
                                        const VehicleState& state, double dt_s) {
  // Yaw set-point: integrate the rate command, kept near the actual yaw.
  const double yaw = YawOf(state.q_W_B);
  yaw_setpoint_rad_ = WrapAngle(yaw_setpoint_rad_ + cmd.yaw_rate_rad_s * dt_s);
  const double lead = std::clamp(WrapAngle(yaw_setpoint_rad_ - yaw), -params_.max_yaw_lead_rad,
                                 params_.max_yaw_lead_rad);
  yaw_setpoint_rad_ = WrapAngle(yaw + lead);

  const Eigen::Quaterniond q_des =
      Eigen::AngleAxisd(yaw_setpoint_rad_, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(cmd.pitch_rad, Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(cmd.roll_rad, Eigen::Vector3d::UnitX());
  const Eigen::Quaterniond q_err = state.q_W_B.conjugate() * q_des;
  const Eigen::Vector3d e = 2.0 * (q_err.w() >= 0 ? 1.0 : -1.0) * q_err.vec();

  const Eigen::Vector3d yaw_rate_B =
      state.q_W_B.conjugate() * Eigen::Vector3d(0.0, 0.0, cmd.yaw_rate_rad_s);
  const Eigen::Vector3d omega_des = params_.attitude_gain_1_s.cwiseProduct(e) + yaw_rate_B;
  const Eigen::Vector3d alpha_des = params_.rate_gain_1_s.cwiseProduct(omega_des - state.omega_B);
  const Eigen::Vector3d J_omega = inertia_kg_m2_.cwiseProduct(state.omega_B);
  const Eigen::Vector3d torque = inertia_kg_m2_.cwiseProduct(alpha_des) + state.omega_B.cross(J_omega);
  return mixer_.Mix(cmd.thrust_N, torque);
}

}  // namespace murk::controller
