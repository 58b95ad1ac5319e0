#include "models/camera_model.h"

#include <Eigen/Dense>

#include <cmath>

namespace murk {
namespace {

// dθ_d/dθ = 1 + 3k1·θ² + 5k2·θ⁴ + 7k3·θ⁶ + 9k4·θ⁸.
double EquidistantThetaSlope(double theta, const double* d) {
  const double t2 = theta * theta;
  return 1.0 + t2 * (3.0 * d[0] + t2 * (5.0 * d[1] + t2 * (7.0 * d[2] + t2 * 9.0 * d[3])));
}

}  // namespace

CameraModel::CameraModel(const CameraIntrinsics& k) : k_(k), d_(k.Coefficients()) {
  if (k.distortion == DistortionModel::kEquidistant && (k.p1 != 0.0 || k.p2 != 0.0))
    throw ConfigError("intrinsics: p1, p2: an equidistant camera has k1..k4, not radtan's p1, p2");
  if (k.distortion == DistortionModel::kRadTan && (k.k3 != 0.0 || k.k4 != 0.0))
    throw ConfigError("intrinsics: k3, k4: a radtan camera has k1, k2, p1, p2 (k3 and k4 are equidistant's)");
}

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& x_n, Eigen::Matrix2d* J) const {
  const double x = x_n.x(), y = x_n.y();
  Eigen::Vector2d d;
  DistortPoint(k_.distortion, d_.data(), x, y, &d.x(), &d.y());
  if (!J) return d;
  const double r2 = x * x + y * y;
  if (k_.distortion == DistortionModel::kRadTan) {
    const double radial = 1.0 + k_.k1 * r2 + k_.k2 * r2 * r2;
    const double dradial_dr2 = k_.k1 + 2.0 * k_.k2 * r2;  // ∂r²/∂x = 2x
    (*J)(0, 0) = radial + x * dradial_dr2 * 2.0 * x + 2.0 * k_.p1 * y + k_.p2 * 6.0 * x;
    (*J)(0, 1) = x * dradial_dr2 * 2.0 * y + 2.0 * k_.p1 * x + k_.p2 * 2.0 * y;
    (*J)(1, 0) = y * dradial_dr2 * 2.0 * x + k_.p1 * 2.0 * x + 2.0 * k_.p2 * y;
    (*J)(1, 1) = radial + y * dradial_dr2 * 2.0 * y + k_.p1 * 6.0 * y + 2.0 * k_.p2 * x;
    return d;
  }
  if (r2 <= 1e-16) {  // s = 1 and s'(r)/r·x_n·x_nᵀ = O(r²) (DistortPoint's cut)
    J->setIdentity();
    return d;
  }
  const double r = std::sqrt(r2), theta = std::atan(r);
  const double theta_d = EquidistantTheta(theta, d_.data());
  const double s = theta_d / r;
  const double ds_dr = (EquidistantThetaSlope(theta, d_.data()) * r / (1.0 + r2) - theta_d) / r2;
  *J = s * Eigen::Matrix2d::Identity() + (ds_dr / r) * x_n * x_n.transpose();
  return d;
}

Eigen::Vector2d CameraModel::Undistort(const Eigen::Vector2d& x_d) const {
  if (k_.distortion == DistortionModel::kEquidistant) {
    const double theta_d = x_d.norm();
    if (theta_d < 1e-12) return x_d;
    double theta = theta_d;
    for (int i = 0; i < 20; ++i) {
      const double step = (EquidistantTheta(theta, d_.data()) - theta_d) / EquidistantThetaSlope(theta, d_.data());
      theta -= step;
      if (std::abs(step) < 1e-15) break;
    }
    return x_d * (std::tan(theta) / theta_d);
  }
  Eigen::Vector2d x = x_d;
  for (int i = 0; i < 20; ++i) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d r = Distort(x, &J) - x_d;
    if (r.squaredNorm() < 1e-26) break;
    x -= J.partialPivLu().solve(r);
  }
  return x;
}

bool CameraModel::Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
                          Eigen::Matrix<double, 2, 3>* J) const {
  if (p_C.z() <= 1e-9) return false;
  const double inv_z = 1.0 / p_C.z();
  const Eigen::Vector2d x_n = p_C.head<2>() * inv_z;
  Eigen::Matrix2d J_d;
  const Eigen::Vector2d x_d = Distort(x_n, J ? &J_d : nullptr);
  *uv = Eigen::Vector2d(k_.fx * x_d.x() + k_.cx, k_.fy * x_d.y() + k_.cy);
  if (J) {
    Eigen::Matrix<double, 2, 3> J_n;  // ∂x_n/∂p_C
    J_n << inv_z, 0.0, -p_C.x() * inv_z * inv_z, 0.0, inv_z, -p_C.y() * inv_z * inv_z;
    const Eigen::DiagonalMatrix<double, 2> F(k_.fx, k_.fy);
    *J = F * J_d * J_n;
  }
  return InImage(*uv);
}

Eigen::Vector3d CameraModel::Unproject(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d x_d((uv.x() - k_.cx) / k_.fx, (uv.y() - k_.cy) / k_.fy);
  const Eigen::Vector2d x_n = Undistort(x_d);
  return Eigen::Vector3d(x_n.x(), x_n.y(), 1.0).normalized();
}

bool CameraModel::InImage(const Eigen::Vector2d& uv, double margin) const {
  return uv.x() >= -0.5 + margin && uv.y() >= -0.5 + margin && uv.x() <= k_.width - 0.5 - margin &&
         uv.y() <= k_.height - 0.5 - margin;
}

}  // namespace murk
