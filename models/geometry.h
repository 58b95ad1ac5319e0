// Rotations, one header for every folder: the skew matrix, the exponential
// and logarithm of SO(3) and its right Jacobian (the filter's and the
// calibrator's), yaw and tilt of an attitude (the controllers'), the angle
// between two rotations, and degree conversions.
//
//   Exp(φ) = rotation by θ = |φ| about φ/θ;  Log(Exp(φ)) = φ for θ < π;
//   Exp(φ + δ) ≈ Exp(φ)·Exp(J_r(φ)·δ),
//   J_r(φ) = I − (1 − cos θ)/θ²·[φ]× + (θ − sin θ)/θ³·[φ]×²
// (tests/models/geometry_test.cc checks them on random rotations, J_r
// against finite differences near 0 and near π).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace murk {

constexpr double Degrees(double rad) { return rad * 180.0 / M_PI; }
constexpr double Radians(double deg) { return deg * M_PI / 180.0; }

/// [a]×, so that [a]×·b = a × b.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

/// Exp(φ) as a unit quaternion.
inline Eigen::Quaterniond ExpQ(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(theta, phi / theta));
}

inline Eigen::Matrix3d Exp(const Eigen::Vector3d& phi) { return ExpQ(phi).toRotationMatrix(); }

/// Log(q): the rotation vector of q (|φ| ≤ π).
inline Eigen::Vector3d LogQ(Eigen::Quaterniond q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return 2.0 * std::atan2(s, q.w()) * q.vec() / s;
}

/// J_r(φ) (above); its series to second order below θ² = 1e-10.
inline Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm();
  const Eigen::Matrix3d k = Skew(phi);
  if (t2 < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * k + k * k / 6.0;
  const double t = std::sqrt(t2);
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(t)) / t2 * k + (t - std::sin(t)) / (t2 * t) * k * k;
}

/// ZYX Euler yaw of a B→W rotation, rad in (−π, π].
inline double YawOf(const Eigen::Quaterniond& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

/// Tilt: the angle between B's z axis and W's z axis, rad.
inline double TiltOf(const Eigen::Quaterniond& q) {
  const double cos_tilt = (q.toRotationMatrix() * Eigen::Vector3d::UnitZ()).z();
  return std::acos(std::clamp(cos_tilt, -1.0, 1.0));
}

/// The angle of aᵀ·b, degrees: cos θ = (tr(aᵀ·b) − 1)/2.
inline double RotationBetweenDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(0.5 * ((a.transpose() * b).trace() - 1.0), -1.0, 1.0);
  return Degrees(std::acos(c));
}

/// The angle between two attitudes' gravity directions in B (Rᵀ e_z),
/// degrees: how far apart their tilts are, whatever their yaws.
inline double TiltBetweenDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Vector3d ga = a.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d gb = b.conjugate() * Eigen::Vector3d::UnitZ();
  return Degrees(std::atan2(ga.cross(gb).norm(), ga.dot(gb)));
}

}  // namespace murk
