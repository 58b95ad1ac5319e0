#include "estimator/zero_velocity.h"

#include <algorithm>
#include <cmath>

#include "estimator/state_helper.h"

namespace murk::estimator {

double MedianPixelMotion(const std::vector<LandmarkPixel>& previous, const std::vector<LandmarkPixel>& current,
                         int* common) {
  std::vector<double> motion;
  for (const LandmarkPixel& c : current)
    for (const LandmarkPixel& p : previous)
      if (p.id == c.id) motion.push_back((c.uv - p.uv).norm());
  *common = static_cast<int>(motion.size());
  if (motion.empty()) return 0.0;
  const auto mid = motion.begin() + static_cast<std::ptrdiff_t>(motion.size() / 2);
  std::nth_element(motion.begin(), mid, motion.end());
  if (motion.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(motion.begin(), mid));
}

void ImuWindow::Add(const Eigen::Vector3d& omega_m, const Eigen::Vector3d& f_m, double dt_s) {
  ++n_;
  duration_s_ += dt_s;
  omega_sum_ += omega_m;
  f_sum_ += f_m;
  f_sq_sum_ += f_m.squaredNorm();
}

// tr Cov(f) = E|f|² − |E f|² (clamped: rounding may take it below zero).
double ImuWindow::accel_std_m_s2() const {
  if (n_ < 2) return 0.0;
  const double n = static_cast<double>(n_);
  return std::sqrt(std::max(0.0, (f_sq_sum_ - f_sum_.squaredNorm() / n) / (n - 1.0)));
}

StillnessEvidence ZeroVelocityDetector::AddFrame(int camera, std::vector<LandmarkPixel> pixels, const ImuWindow& imu,
                                                 const Eigen::Vector3d& b_g) {
  StillnessEvidence e;
  std::vector<LandmarkPixel>& previous = previous_[static_cast<std::size_t>(camera)];
  e.pixel_motion_px = MedianPixelMotion(previous, pixels, &e.landmarks);
  previous = std::move(pixels);
  e.rate_rad_s = (imu.mean_omega_rad_s() - b_g).norm();
  e.accel_std_m_s2 = imu.accel_std_m_s2();
  e.still = e.landmarks >= params_.min_landmarks && e.pixel_motion_px <= params_.max_pixel_motion_px &&
            imu.samples() > 0 && e.rate_rad_s <= params_.max_rate_rad_s &&
            e.accel_std_m_s2 <= params_.max_accel_std_m_s2;
  int& run = still_frames_[static_cast<std::size_t>(camera)];
  run = e.still ? run + 1 : 0;
  seen_[static_cast<std::size_t>(camera)] = true;
  return e;
}

bool ZeroVelocityDetector::stationary() const {
  bool any = false;
  for (int c = 0; c < kCameras; ++c) {
    if (!seen_[static_cast<std::size_t>(c)]) continue;
    if (still_frames_[static_cast<std::size_t>(c)] < params_.min_frames) return false;
    any = true;
  }
  return any;
}

void ZeroVelocityDetector::Restart() {
  for (auto& p : previous_) p.clear();
  seen_ = {};
  still_frames_ = {};
}

void ZeroVelocityUpdate(const ZeroVelocityParams& params, double gyro_noise_density_rad_s_rthz,
                        const ImuWindow& window, FilterState& x, Eigen::MatrixXd& P) {
  // The measured entries (δv, then δb_g) and their noise variances.
  const bool rate = params.update_gyro_bias && window.duration_s() > 0.0;
  const int m = rate ? 6 : 3;
  Eigen::VectorXd r(m), var(m);
  r.head<3>() = -x.v_W;
  var.head<3>().setConstant(params.velocity_sigma_m_s * params.velocity_sigma_m_s);
  if (rate) {
    r.tail<3>() = window.mean_omega_rad_s() - x.b_g;
    var.tail<3>().setConstant(gyro_noise_density_rad_s_rthz * gyro_noise_density_rad_s_rthz / window.duration_s() +
                              params.rate_sigma_rad_s * params.rate_sigma_rad_s);
  }
  // H selects state entries: P·Hᵀ is their columns, H·P·Hᵀ those columns' rows.
  std::vector<int> rows;
  for (int i = 0; i < 3; ++i) rows.push_back(kV + i);
  if (rate)
    for (int i = 0; i < 3; ++i) rows.push_back(kBg + i);
  Eigen::MatrixXd P_Ht(P.rows(), m);
  for (int j = 0; j < m; ++j) P_Ht.col(j) = P.col(rows[static_cast<std::size_t>(j)]);
  Eigen::MatrixXd S(m, m);
  for (int i = 0; i < m; ++i) S.row(i) = P_Ht.row(rows[static_cast<std::size_t>(i)]);
  S.diagonal() += var;
  EkfUpdate(x, P, P_Ht, S, r);
}

}  // namespace murk::estimator
