#include "estimator/initialization.h"

#include <cmath>
#include <cstdio>

#include "estimator/state_helper.h"

namespace murk::estimator {

RestNoise MeasureRestNoise(const std::vector<ImuSample>& samples) {
  RestNoise rest;
  if (samples.size() < 20) return rest;  // no estimate of a spread from a handful
  const double n = static_cast<double>(samples.size());
  Eigen::Vector3d mw = Eigen::Vector3d::Zero(), mf = Eigen::Vector3d::Zero();
  for (const auto& s : samples) {
    mw += s.omega_B / n;
    mf += s.f_B / n;
  }
  Eigen::Vector3d vw = Eigen::Vector3d::Zero(), vf = Eigen::Vector3d::Zero();
  for (const auto& s : samples) {
    vw += (s.omega_B - mw).cwiseAbs2() / (n - 1.0);
    vf += (s.f_B - mf).cwiseAbs2() / (n - 1.0);
  }
  const double dt = ToSeconds(samples.back().t_ns - samples.front().t_ns) / (n - 1.0);
  rest.gyro_rad_s_rthz = vw.cwiseSqrt().mean() * std::sqrt(dt);
  rest.accel_m_s2_rthz = vf.cwiseSqrt().mean() * std::sqrt(dt);
  return rest;
}

ImuNoiseParams CheckImuNoise(const ImuNoiseParams& given, const RestNoise& rest, double max_ratio,
                             std::vector<std::string>* why) {
  ImuNoiseParams used = given;
  if (max_ratio <= 0.0) return used;
  auto check = [&](const char* name, double& sigma, double sigma_rest, const char* unit) {
    if (!(sigma_rest > 0.0)) return;
    const double before = sigma;
    if (sigma > max_ratio * sigma_rest) sigma = max_ratio * sigma_rest;
    if (sigma == before || !why) return;
    char text[240];
    std::snprintf(text, sizeof text, "%s %.3g %s is %.3g x what the IMU shows at rest (%.3g): the filter uses %.3g",
                  name, before, unit, before / sigma_rest, sigma_rest, sigma);
    why->push_back(text);
  };
  check("accelerometer noise density", used.accel_noise_density_m_s2_rthz, rest.accel_m_s2_rthz, "m/s2/sqrt(Hz)");
  check("gyroscope noise density", used.gyro_noise_density_rad_s_rthz, rest.gyro_rad_s_rthz, "rad/s/sqrt(Hz)");
  return used;
}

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
