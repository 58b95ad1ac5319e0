#include "estimator/ekf_state.h"

#include <cmath>

#include "models/geometry.h"

namespace murk::estimator {
namespace {

// The smallest rotation vector θ with Exp(θ)·a = b (a, b unit, not opposite).
Eigen::Vector3d RotationBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d c = a.cross(b);
  const double s = c.norm(), d = a.dot(b);
  if (s < 1e-15) return Eigen::Vector3d::Zero();
  return std::atan2(s, d) * c / s;
}

}  // namespace

void SetBearing(LandmarkState& l, const Eigen::Vector3d& mu_new) {
  l.q_mu = (ExpQ(RotationBetween(l.bearing(), mu_new.normalized())) * l.q_mu).normalized();
}

Eigen::Vector2d BearingMinus(const Eigen::Vector3d& mu_a, const LandmarkState& b) {
  return b.Tangent().transpose() * RotationBetween(b.bearing(), mu_a);
}

FilterState BoxPlus(const FilterState& x, const Eigen::VectorXd& dx) {
  FilterState y = x;
  y.p_W += dx.segment<3>(kP);
  y.v_W += dx.segment<3>(kV);
  y.q_W_B = (ExpQ(dx.segment<3>(kTheta)) * x.q_W_B).normalized();
  y.b_a += dx.segment<3>(kBa);
  y.b_g += dx.segment<3>(kBg);
  for (int c = 0; c < kCameras; ++c) {
    const int k = CameraIndex(c);
    y.cameras[c].q_B_C = (ExpQ(dx.segment<3>(k)) * x.cameras[c].q_B_C).normalized();
    y.cameras[c].p_B_C += dx.segment<3>(k + 3);
    y.cameras[c].time_offset_s += dx(k + kTimeOffset);
  }
  for (std::size_t i = 0; i < x.landmarks.size(); ++i) {
    LandmarkState& l = y.landmarks[i];
    if (!l.active) continue;
    const int k = LandmarkIndex(static_cast<int>(i));
    l.q_mu = (ExpQ(x.landmarks[i].Tangent() * dx.segment<2>(k)) * x.landmarks[i].q_mu).normalized();
    l.rho += dx(k + 2);
  }
  return y;
}

Eigen::VectorXd BoxMinus(const FilterState& a, const FilterState& b) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(b.dim());
  d.segment<3>(kP) = a.p_W - b.p_W;
  d.segment<3>(kV) = a.v_W - b.v_W;
  d.segment<3>(kTheta) = LogQ(a.q_W_B * b.q_W_B.conjugate());
  d.segment<3>(kBa) = a.b_a - b.b_a;
  d.segment<3>(kBg) = a.b_g - b.b_g;
  for (int c = 0; c < kCameras; ++c) {
    const int k = CameraIndex(c);
    d.segment<3>(k) = LogQ(a.cameras[c].q_B_C * b.cameras[c].q_B_C.conjugate());
    d.segment<3>(k + 3) = a.cameras[c].p_B_C - b.cameras[c].p_B_C;
    d(k + kTimeOffset) = a.cameras[c].time_offset_s - b.cameras[c].time_offset_s;
  }
  for (std::size_t i = 0; i < b.landmarks.size(); ++i) {
    if (!b.landmarks[i].active) continue;
    const int k = LandmarkIndex(static_cast<int>(i));
    d.segment<2>(k) = BearingMinus(a.landmarks[i].bearing(), b.landmarks[i]);
    d(k + 2) = a.landmarks[i].rho - b.landmarks[i].rho;
  }
  return d;
}

void CameraPose(const FilterState& x, int camera, Eigen::Matrix3d* R_W_C, Eigen::Vector3d* p_W_C) {
  const Extrinsics& e = x.cameras[static_cast<std::size_t>(camera)];
  const Eigen::Matrix3d R_W_B = x.q_W_B.toRotationMatrix();
  *R_W_C = R_W_B * e.q_B_C.toRotationMatrix();
  *p_W_C = x.p_W + R_W_B * e.p_B_C;
}

bool AllFinite(const FilterState& x) {
  bool ok = x.p_W.allFinite() && x.v_W.allFinite() && x.q_W_B.coeffs().allFinite() && x.b_a.allFinite() &&
            x.b_g.allFinite();
  for (const auto& l : x.landmarks) ok = ok && (!l.active || (std::isfinite(l.rho) && l.q_mu.coeffs().allFinite()));
  return ok;
}

}  // namespace murk::estimator
