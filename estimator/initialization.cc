#include "estimator/initialization.h"

#include <cmath>
#include <cstdio>

#include "estimator/state_helper.h"

namespace murk::estimator {

std::string InitializeStatic(const std::vector<ImuSample>& samples, const Eigen::Vector3d& start_p_W,
                             double start_yaw_rad, const EkfParams& params, const ImuNoiseParams& imu, FilterState& x,
                             Eigen::MatrixXd& P) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  for (const auto& s : samples) {
    f += s.f_B;
    w += s.omega_B;
  }
  f /= static_cast<double>(samples.size());
  w /= static_cast<double>(samples.size());
  const Eigen::Vector3d n = f.normalized();
  const double roll = std::atan2(n.y(), n.z());
  const double pitch = std::atan2(-n.x(), std::hypot(n.y(), n.z()));
  x.q_W_B = Eigen::AngleAxisd(start_yaw_rad, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  x.p_W = start_p_W;
  x.v_W.setZero();
  x.b_g = w;
  x.b_a = (f.norm() - kGravity_m_s2) * n;
  ResetCovariance(params, P);
  SetStaticTiltAndBiasCovariance(params, imu, x.q_W_B, P);
  char text[160];
  std::snprintf(text, sizeof text,
                "initialised from %zu static IMU samples: roll %.4f pitch %.4f rad, gyro bias %.2e %.2e %.2e rad/s",
                samples.size(), roll, pitch, w.x(), w.y(), w.z());
  return text;
}

}  // namespace murk::estimator
