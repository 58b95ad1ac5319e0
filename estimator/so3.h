// Rotations as the filter uses them: skew matrix, exponential and logarithm
// of SO(3), and the right Jacobian J_r with
//   Exp(φ + δ) ≈ Exp(φ)·Exp(J_r(φ)·δ),
//   J_r(φ) = I − (1 − cos θ)/θ²·[φ]× + (θ − sin θ)/θ³·[φ]×²,   θ = |φ|.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace murk::estimator {

/// [a]×, so that [a]×·b = a × b.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

/// Exp(φ) as a unit quaternion (rotation by |φ| about φ/|φ|).
inline Eigen::Quaterniond ExpQ(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  const Eigen::Vector3d axis = phi / theta;
  return Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis));
}

inline Eigen::Matrix3d Exp(const Eigen::Vector3d& phi) { return ExpQ(phi).toRotationMatrix(); }

/// Log(q): the rotation vector of q (|φ| ≤ π).
inline Eigen::Vector3d LogQ(Eigen::Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return 2.0 * std::atan2(s, q.w()) * q.vec() / s;
}

inline Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm();
  const Eigen::Matrix3d k = Skew(phi);
  if (t2 < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * k + k * k / 6.0;
  const double t = std::sqrt(t2);
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(t)) / t2 * k + (t - std::sin(t)) / (t2 * t) * k * k;
}

}  // namespace murk::estimator
