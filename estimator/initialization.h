// Starting the filter: the static initialisation on the ground.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "estimator/ekf_params.h"
#include "estimator/ekf_state.h"
#include "models/imu_spec.h"
#include "models/messages.h"

namespace murk::estimator {

/// The white-noise densities an IMU's samples at rest show: per sensor, the
/// standard deviation about the mean on each axis times √Δt̄ (Δt̄ the mean
/// sample interval), averaged over the axes.  Motion during the "rest"
/// (a hand's tremor) only raises them.
struct RestNoise {
  double gyro_rad_s_rthz{0.0};
  double accel_m_s2_rthz{0.0};
};
RestNoise MeasureRestNoise(const std::vector<ImuSample>& samples);

/// The IMU noise the filter uses: `given` (the calibration's), but a
/// white-noise density σ above `max_ratio`·σ_rest is lowered to that.
/// Such a value is a units or definition error (a per-sample σ given as a
/// density, say), and believed it leaves the scale unobservable: on a
/// handheld clip whose accelerometer claims 318× its rest noise, the path
/// came out 3× too long (docs/hardware.md).  Only the upper side is
/// checked: a "rest" often is not one (a vehicle settling on its legs, a
/// hand), so a σ_rest above σ proves nothing.  A σ_rest of 0 (noise-free,
/// or too few samples) and `max_ratio` 0 (the check off) keep the given
/// value; the random walks are always the given ones.  `why`, if not null,
/// gets one line per lowered value.
ImuNoiseParams CheckImuNoise(const ImuNoiseParams& given, const RestNoise& rest, double max_ratio,
                             std::vector<std::string>* why = nullptr);

/// The robot state and covariance from IMU samples at rest.  At rest the
/// mean specific force is f̄ = R_W_Bᵀ·g_up + b_a (+ the mean's noise),
/// g_up = (0, 0, g), and the mean rate ω̄ = b_g:
///   roll = atan2(n_y, n_z), pitch = atan2(−n_x, √(n_y² + n_z²)), n = f̄/|f̄|,
///   yaw = `start_yaw_rad`, p = `start_p_W` (the take-off pose defines W), v = 0,
///   b_a = (|f̄| − g)·n (the bias along f̄; the rest is correlated with the
///   tilt, see SetStaticTiltAndBiasCovariance), b_g = ω̄.
/// Sets x's robot part and P (ResetCovariance, then the static tilt/bias
/// blocks); returns the log line.  `samples` must not be empty.
std::string InitializeStatic(const std::vector<ImuSample>& samples, const Eigen::Vector3d& start_p_W,
                             double start_yaw_rad, const EkfParams& params, const ImuNoiseParams& imu, FilterState& x,
                             Eigen::MatrixXd& P);

}  // namespace murk::estimator
