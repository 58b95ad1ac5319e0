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
