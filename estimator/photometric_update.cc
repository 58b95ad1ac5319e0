#include "estimator/photometric_update.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "estimator/propagation.h"
#include "models/geometry.h"
#include "estimator/state_helper.h"

namespace murk::estimator {
namespace {

constexpr double kMaxWarpAreaRatio = 4.0;  // a patch's area scale, either way

}  // namespace

bool ProjectLandmark(const CameraModel& model, const LandmarkState& l, Eigen::Vector2d* uv,
                     Eigen::Matrix2d* d_uv_d_mu) {
  const Eigen::Vector3d mu = l.bearing();
  Eigen::Matrix<double, 2, 3> J;
  if (!model.Project(mu, uv, &J)) return false;
  if (d_uv_d_mu) *d_uv_d_mu = J * (-Skew(mu) * l.Tangent());
  return true;
}

bool PatchWarp(const CameraModel& model, const Eigen::Vector3d& p_C, const Eigen::Matrix3d& R_C0_C,
               const Eigen::Vector3d& p_C0_C, Eigen::Matrix2d* warp) {
  const Eigen::Vector3d p0 = R_C0_C * p_C + p_C0_C;
  if (p0.z() <= 1e-6 || p_C.z() <= 1e-6) return false;
  const CameraIntrinsics& k = model.intrinsics();
  const Eigen::Vector2d x_n = p0.head<2>() / p0.z();  // the ray of u0 = π(p0)
  Eigen::Matrix2d d_xd_d_xn;
  model.Distort(x_n, &d_xd_d_xn);
  const Eigen::Matrix2d d_xn_d_u = d_xd_d_xn.inverse() * Eigen::Vector2d(1.0 / k.fx, 1.0 / k.fy).asDiagonal();
  const Eigen::Vector3d n(x_n.x(), x_n.y(), 1.0);
  const Eigen::Vector3d b = n.normalized();
  const Eigen::Matrix<double, 3, 2> d_b_d_u =
      (Eigen::Matrix3d::Identity() - b * b.transpose()).leftCols<2>() * d_xn_d_u / n.norm();
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> d_u_d_p;
  model.Project(p_C, &uv, &d_u_d_p);  // the Jacobian even where u leaves the image
  *warp = d_u_d_p * R_C0_C.transpose() * p0.norm() * d_b_d_u;
  return warp->allFinite();
}

Eigen::Vector2d PixelVelocity(const CameraModel& model, const LandmarkState& l, const Eigen::Vector3d& omega_C,
                              const Eigen::Vector3d& v_C) {
  const Eigen::Vector3d mu = l.bearing();
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J;
  model.Project(mu, &uv, &J);
  return J * (-omega_C.cross(mu) - l.rho * v_C);
}

OffsetMotion::OffsetMotion(const Eigen::Vector3d& omega_C, const Eigen::Vector3d& v_C)
    : bounds_s_{0.0, 0.0}, omega_C_{omega_C}, v_C_(v_C) {}

OffsetMotion::OffsetMotion(const FilterState& x, int camera, const RateHistory& rates, const Eigen::Vector3d& omega_B) {
  const CameraMotion at = CameraMotionOf(x, camera, omega_B);
  v_C_ = at.v_C;
  if (rates.omega_B.empty()) {
    bounds_s_ = {0.0, 0.0};
    omega_C_ = {at.omega_C};
    return;
  }
  const Eigen::Matrix3d R_C_B = x.cameras[static_cast<std::size_t>(camera)].q_B_C.toRotationMatrix().transpose();
  bounds_s_ = rates.bounds_s;
  omega_C_.reserve(rates.omega_B.size());
  for (const Eigen::Vector3d& w : rates.omega_B) omega_C_.push_back(R_C_B * w);
}

// Both count the inner bounds s_1 … s_n−1 below (or not above) s.
int OffsetMotion::IntervalEnding(double s) const {
  return static_cast<int>(std::lower_bound(bounds_s_.begin() + 1, bounds_s_.end() - 1, s) - (bounds_s_.begin() + 1));
}

int OffsetMotion::IntervalStarting(double s) const {
  return static_cast<int>(std::upper_bound(bounds_s_.begin() + 1, bounds_s_.end() - 1, s) - (bounds_s_.begin() + 1));
}

Eigen::Vector3d OffsetMotion::RateAt(double s) const { return omega_C_[static_cast<std::size_t>(IntervalEnding(s))]; }

LandmarkStep OffsetMotion::Carry(const LandmarkState& l, double s) const {
  LandmarkStep total;
  total.next = l;
  total.d_landmark.setIdentity();
  if (!std::isfinite(s)) return total;  // the walk below would never reach it (MeasureLandmark refuses it first)
  // Walk from 0 towards s, one interval (or the held end rates) at a time.
  const int n = static_cast<int>(omega_C_.size());
  double at = 0.0;
  while (at != s) {
    int k;  // the interval the walk is in
    double to;
    if (s > at) {
      k = IntervalStarting(at);
      to = k + 1 < n ? std::min(s, bounds_s_[static_cast<std::size_t>(k + 1)]) : s;
    } else {
      k = IntervalEnding(at);
      to = k > 0 ? std::max(s, bounds_s_[static_cast<std::size_t>(k)]) : s;
    }
    const LandmarkStep step = PropagateLandmark(total.next, omega_C_[static_cast<std::size_t>(k)], v_C_, to - at);
    total.next = step.next;
    total.d_landmark = step.d_landmark * total.d_landmark;
    at = to;
  }
  return total;
}

bool MeasureLandmark(const CameraModel& model, const LandmarkState& l, const Eigen::Vector3d& delta,
                     const OffsetMotion& motion, const ImagePyramid& pyramid, const MultilevelPatch& patch,
                     const Eigen::Matrix2d& warp, const PatchParams& params, double huber_k,
                     PhotometricMeasurement* m) {
  if (!delta.allFinite()) return false;  // a non-finite covariance's iterate: the landmark goes
  LandmarkState li = l;
  li.q_mu = ExpQ(l.Tangent() * delta.head<2>()) * l.q_mu;
  // The iterate at its exposure, t̂ − δt_d.
  const LandmarkStep exposed = motion.Carry(li, -delta(2));
  Eigen::Matrix2d d_uv_d_mu;
  if (!ProjectLandmark(model, exposed.next, &m->uv, &d_uv_d_mu)) return false;
  const Eigen::Vector2d u_dot = PixelVelocity(model, exposed.next, motion.RateAt(-delta(2)), motion.v_C());
  m->d_uv << d_uv_d_mu * exposed.d_landmark.topLeftCorner<2, 2>(), -u_dot;
  m->lin = LinearizePatch(pyramid, patch, m->uv, warp, params, huber_k);
  if (m->lin.valid) m->H = m->lin.A * m->d_uv;
  return true;
}

UpdateOutcome UpdateLandmark(const EkfParams& params, const CameraModel& model, int slot, const ImagePyramid& pyramid,
                             const PatchView& view, const Eigen::Vector3d& omega_B, const RateHistory& rates,
                             FilterState& x, Eigen::MatrixXd& P) {
  const LandmarkState& l = x.landmarks[static_cast<std::size_t>(slot)];
  const EkfCameraParams& cam = CameraParamsOf(params, l.camera);
  const int k = LandmarkIndex(slot);
  // The patch's warp from the view it was extracted in (held over the
  // iterations); a patch seen at more than twice or half its size
  // (|det W| outside [1/kMaxWarpAreaRatio, kMaxWarpAreaRatio]) no longer matches.
  Eigen::Matrix3d R_W_C;
  Eigen::Vector3d p_W_C;
  CameraPose(x, l.camera, &R_W_C, &p_W_C);
  const Eigen::Matrix3d R_C0_C = view.R_W_C0.transpose() * R_W_C;
  Eigen::Matrix2d warp;
  const Eigen::Vector3d p_C0_C = view.R_W_C0.transpose() * (p_W_C - view.p_W_C0);
  if (!PatchWarp(model, l.bearing() / std::max(l.rho, 1e-3), R_C0_C, p_C0_C, &warp) ||
      !(std::abs(warp.determinant()) >= 1.0 / kMaxWarpAreaRatio && std::abs(warp.determinant()) <= kMaxWarpAreaRatio))
    return UpdateOutcome::kRejected;
  // (δμ, δt_d): the bearing's two coordinates and the camera's time offset.
  const int td = TimeOffsetIndex(l.camera);
  Eigen::Matrix3d P_dd;
  P_dd.topLeftCorner<2, 2>() = P.block<2, 2>(k, k);
  P_dd.topRightCorner<2, 1>() = P.block<2, 1>(k, td);
  P_dd.bottomLeftCorner<1, 2>() = P.block<1, 2>(td, k);
  P_dd(2, 2) = P(td, td);
  const OffsetMotion motion(x, l.camera, rates, omega_B);
  const double nominal_var = cam.intensity_sigma * cam.intensity_sigma;
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();
  Eigen::Vector2d r = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 2, 3> H = Eigen::Matrix<double, 2, 3>::Zero();
  Eigen::Matrix2d S = Eigen::Matrix2d::Identity();
  PhotometricMeasurement m;
  for (int it = 0; it < params.max_iterations; ++it) {
    // The iterate μ_i = μ̂ ⊞ δμ_i (δμ in μ̂'s tangent N), t_d = t̂_d + δt_d,i.
    if (!MeasureLandmark(model, l, delta, motion, pyramid, view.patch, warp, params.patch, cam.huber_k, &m))
      return UpdateOutcome::kLeftImage;
    if (!m.lin.valid) break;
    H = m.H;
    // The patch's own misfit, where it exceeds σ_I: model error that
    // grows with the patch's contrast (interpolation across a hot edge).
    const double var = std::max(nominal_var, m.lin.residual_variance);
    S = H * P_dd * H.transpose() + var * Eigen::Matrix2d::Identity();
    r = -m.lin.b + H * delta;
    const Eigen::Vector3d next = P_dd * H.transpose() * S.ldlt().solve(r);
    const double step_px = (m.d_uv * (next - delta)).norm();
    delta = next;
    if (step_px < params.iteration_tolerance_px) break;
  }
  const PhotometricLinearization& lin = m.lin;
  const bool gated = lin.valid && r.dot(S.ldlt().solve(r)) <= params.mahalanobis_gate &&
                     lin.gain >= 1.0 / cam.max_gain_change && lin.gain <= cam.max_gain_change &&
                     lin.mean_abs_residual <= std::max(cam.max_mean_abs_residual,
                                                       cam.max_relative_residual * view.patch.contrast);
  if (!gated) return UpdateOutcome::kRejected;
  const Eigen::Matrix<double, Eigen::Dynamic, 2> P_Ht =
      P.middleCols<2>(k) * H.leftCols<2>().transpose() + P.col(td) * H.col(2).transpose();
  EkfUpdate(x, P, P_Ht, S, r);
  return UpdateOutcome::kUpdated;
}

}  // namespace murk::estimator
