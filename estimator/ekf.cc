#include "estimator/ekf.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "estimator/so3.h"
#include "models/cpu_clock.h"

namespace murk::estimator {
namespace {

constexpr double kMaxWarpAreaRatio = 4.0;  // a patch's area scale, either way

const char* NameOf(int c) { return murk::NameOf(kCameraIds[static_cast<std::size_t>(c)]); }

cv::Mat MatOf(const Image& image) {
  const int type = image.format == Image::Format::kMono16 ? CV_16U : CV_8U;
  return cv::Mat(image.height, image.width, type, const_cast<std::uint8_t*>(image.data.data()));
}

// P ← ½(P + Pᵀ) in place: each pair of mirrored entries gets the same sum
// (a + b = b + a), bit for bit what the expression with a temporary gives.
void Symmetrize(Eigen::MatrixXd& P) {
  const Eigen::Index n = P.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) P(i, j) = P(j, i) = 0.5 * (P(i, j) + P(j, i));
    P(j, j) = 0.5 * (P(j, j) + P(j, j));
  }
}

bool AllFinite(const FilterState& x) {
  bool ok = x.p_W.allFinite() && x.v_W.allFinite() && x.q_W_B.coeffs().allFinite() && x.b_a.allFinite() &&
            x.b_g.allFinite();
  for (const auto& l : x.landmarks) ok = ok && (!l.active || (std::isfinite(l.rho) && l.q_mu.coeffs().allFinite()));
  return ok;
}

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

double DOptimality(const Eigen::MatrixXd& covariance) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success) return 0.0;
  double log_det = 0.0;
  for (int i = 0; i < covariance.rows(); ++i) log_det += 2.0 * std::log(llt.matrixL()(i, i));
  return std::exp(log_det / static_cast<double>(covariance.rows()));
}

Ekf::Ekf(const EkfParams& params, const RigCalibration& rig, const ImuNoiseParams& imu, const EntropyMaskConfig& mask,
         const CornerParams& corners, const Eigen::Vector3d& start_p_W, double start_yaw_rad)
    : params_(params), imu_(imu), corners_(corners), start_p_W_(start_p_W), start_yaw_(start_yaw_rad) {
  noise_.imu = imu;
  noise_.extrinsic_rotation_rad_rts = params.extrinsic_rotation_walk;
  noise_.extrinsic_translation_m_rts = params.extrinsic_translation_walk;
  noise_.bearing_rad_rts = params.bearing_walk;
  noise_.inverse_depth_rts = params.inverse_depth_walk;
  auto setup = [&](int c, bool enabled, const CameraIntrinsics& k, const CameraMount& mount,
                   const EkfCameraParams& p, const EntropyMaskParams& mp) {
    CameraRuntime& cam = cams_[static_cast<std::size_t>(c)];
    cam.enabled = enabled;
    cam.model = CameraModel(k);
    cam.params = p;
    cam.time_offset_s = mount.time_offset_s;
    cam.mask = EntropyMaskTracker(mp, mask.enabled);
    const Eigen::Isometry3d T = mount.T_B_C();
    x_.cameras[static_cast<std::size_t>(c)].q_B_C = Eigen::Quaterniond(T.rotation()).normalized();
    x_.cameras[static_cast<std::size_t>(c)].p_B_C = T.translation();
  };
  setup(0, rig.visible.enabled, rig.visible.intrinsics, rig.visible.mount, params.visible, mask.visible);
  setup(1, rig.thermal.enabled, rig.thermal.intrinsics, rig.thermal.mount, params.thermal, mask.thermal);
  x_.landmarks.assign(static_cast<std::size_t>(params.max_landmarks), LandmarkState{});
  tracks_.assign(static_cast<std::size_t>(params.max_landmarks), Track{});
  P_ = Eigen::MatrixXd::Zero(x_.dim(), x_.dim());
}

void Ekf::Log(std::int64_t t_ns, const std::string& text) { events_.push_back({t_ns, text}); }

void Ekf::ResetCovariance() {
  P_.setZero();
  auto diag = [&](int k, double s) { P_.block<3, 3>(k, k).diagonal().setConstant(s * s); };
  diag(kV, params_.initial_velocity_sigma);
  P_(kTheta, kTheta) = P_(kTheta + 1, kTheta + 1) = params_.initial_tilt_sigma * params_.initial_tilt_sigma;
  P_(kTheta + 2, kTheta + 2) = params_.initial_yaw_sigma * params_.initial_yaw_sigma;
  diag(kBa, params_.initial_accel_bias_sigma);
  diag(kBg, params_.initial_gyro_bias_sigma);
  for (int c = 0; c < kCameras; ++c) {
    if (!cams_[static_cast<std::size_t>(c)].params.estimate_extrinsics) continue;
    diag(CameraIndex(c), params_.extrinsic_rotation_sigma);
    diag(CameraIndex(c) + 3, params_.extrinsic_translation_sigma);
  }
}

void Ekf::SetStaticTiltAndBiasCovariance() {
  // The bias across g_up cannot be told from a tilt: f̄ fixes
  // R̂ᵀ·[g_up]×·δθ + δb_a = n̄ (to first order, with δθ the world-frame
  // attitude error and R̂ = R_W_B).  In world axes β = R̂·δb_a: β_x, β_y keep
  // the bias prior σ_b and tilt the estimate with them, δθ_x = −β_y/g,
  // δθ_y = β_x/g; β_z, the bias along g_up, is known to the mean's noise
  // σ_n = σ_a/√T.  δθ_z, the yaw, keeps its own prior.
  const double g = kGravity_m_s2;
  const double sb = params_.initial_accel_bias_sigma;
  const double sn = imu_.accel_noise_density_m_s2_rthz / std::sqrt(params_.init_duration_s);
  const Eigen::Matrix3d P_beta = Eigen::Vector3d(sb * sb, sb * sb, sn * sn).asDiagonal();
  Eigen::Matrix3d P_theta = Eigen::Vector3d(sb * sb + sn * sn, sb * sb + sn * sn, 0.0).asDiagonal();
  P_theta /= g * g;
  P_theta(2, 2) = params_.initial_yaw_sigma * params_.initial_yaw_sigma;
  Eigen::Matrix3d P_theta_beta = Eigen::Matrix3d::Zero();
  P_theta_beta(0, 1) = -sb * sb / g;
  P_theta_beta(1, 0) = sb * sb / g;
  const Eigen::Matrix3d R = x_.q_W_B.toRotationMatrix();
  P_.block<3, 3>(kTheta, kTheta) = P_theta;
  P_.block<3, 3>(kBa, kBa) = R.transpose() * P_beta * R;
  P_.block<3, 3>(kTheta, kBa) = P_theta_beta * R;
  P_.block<3, 3>(kBa, kTheta) = (P_theta_beta * R).transpose();
}

void Ekf::Initialize(std::int64_t t_ns) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  for (const auto& s : init_samples_) {
    f += s.f_B;
    w += s.omega_B;
  }
  f /= static_cast<double>(init_samples_.size());
  w /= static_cast<double>(init_samples_.size());
  // At rest f̄ = R_W_Bᵀ·g_up + b_a (+ the mean's noise), g_up = (0, 0, g):
  // roll and pitch from f̄'s direction, the bias along it from its length
  // (g is known), yaw given.
  const Eigen::Vector3d n = f.normalized();
  const double roll = std::atan2(n.y(), n.z());
  const double pitch = std::atan2(-n.x(), std::hypot(n.y(), n.z()));
  x_.q_W_B = Eigen::AngleAxisd(start_yaw_, Eigen::Vector3d::UnitZ()) *
             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  x_.p_W = start_p_W_;
  x_.v_W.setZero();
  x_.b_g = w;
  x_.b_a = (f.norm() - kGravity_m_s2) * n;
  ResetCovariance();
  SetStaticTiltAndBiasCovariance();
  t_ns_ = t_ns;
  initialized_ = true;
  last_established_ns_ = t_ns;
  for (auto& cam : cams_) cam.last_active_ns = t_ns;
  char text[160];
  std::snprintf(text, sizeof text, "initialised from %zu static IMU samples: roll %.4f pitch %.4f rad, gyro bias %.2e %.2e %.2e rad/s",
                init_samples_.size(), roll, pitch, w.x(), w.y(), w.z());
  Log(t_ns, text);
  init_samples_.clear();
}

void Ekf::AddImu(const ImuSample& sample) {
  if (!initialized_) {
    init_samples_.push_back(sample);
    if (ToSeconds(sample.t_ns - init_samples_.front().t_ns) >= params_.init_duration_s) Initialize(sample.t_ns);
    last_sample_ = sample;
    return;
  }
  // The rate and specific force over (t_prev, t]: the mean of its two samples.
  ImuSample held = sample;
  if (last_sample_) {
    held.omega_B = 0.5 * (sample.omega_B + last_sample_->omega_B);
    held.f_B = 0.5 * (sample.f_B + last_sample_->f_B);
  }
  while (!queue_.empty()) {
    const Image& front = queue_.front();
    const std::int64_t t_exp = ExposureNs(front);
    if (t_exp > sample.t_ns) break;
    PropagateTo(t_exp, held);
    ProcessImage(front);
    queue_.pop_front();
  }
  PropagateTo(sample.t_ns, held);
  last_sample_ = sample;
}

std::int64_t Ekf::ExposureNs(const Image& image) const {
  return image.t_ns - ToNanoseconds(cams_[static_cast<std::size_t>(IndexOf(image.camera))].time_offset_s);
}

void Ekf::AddImage(const Image& image) {
  const int c = IndexOf(image.camera);
  if (!initialized_ || !cams_[static_cast<std::size_t>(c)].enabled) return;
  const std::int64_t t_exp = ExposureNs(image);
  if (t_exp < t_ns_) {
    Log(image.t_ns, std::string(murk::NameOf(image.camera)) + ": image older than the filter, skipped");
    return;
  }
  if (t_exp == t_ns_ && queue_.empty()) {
    ProcessImage(image);
    return;
  }
  auto it = std::upper_bound(queue_.begin(), queue_.end(), t_exp,
                             [&](std::int64_t t, const Image& im) { return t < ExposureNs(im); });
  queue_.insert(it, image);
}

void Ekf::PropagateTo(std::int64_t t_ns, const ImuSample& held) {
  if (t_ns <= t_ns_) return;
  const double dt = ToSeconds(t_ns - t_ns_);
  FilterState next = Propagate(x_, held.omega_B, held.f_B, dt, &transition_);
  const std::array<bool, kCameras> online = {cams_[0].params.estimate_extrinsics, cams_[1].params.estimate_extrinsics};
  // The state before the step: its landmarks and owners.
  PropagateCovariance(P_, x_, transition_, noise_, online, &F_P_);
  x_ = std::move(next);
  t_ns_ = t_ns;
}

Odometry Ekf::Estimate() const {
  Odometry o;
  o.t_ns = t_ns_;
  o.p_W_B = x_.p_W;
  o.q_W_B = x_.q_W_B;
  o.v_W = x_.v_W;
  if (last_sample_) o.omega_B = last_sample_->omega_B - x_.b_g;
  o.pose_covariance.topLeftCorner<3, 3>() = P_.block<3, 3>(kP, kP);
  o.pose_covariance.topRightCorner<3, 3>() = P_.block<3, 3>(kP, kTheta);
  o.pose_covariance.bottomLeftCorner<3, 3>() = P_.block<3, 3>(kTheta, kP);
  o.pose_covariance.bottomRightCorner<3, 3>() = P_.block<3, 3>(kTheta, kTheta);
  o.velocity_covariance = P_.block<3, 3>(kV, kV);
  return o;
}

void Ekf::RemoveLandmark(int slot) {
  x_.landmarks[static_cast<std::size_t>(slot)].active = false;
  const int k = LandmarkIndex(slot);
  P_.middleRows<3>(k).setZero();
  P_.middleCols<3>(k).setZero();
  tracks_[static_cast<std::size_t>(slot)] = Track{};
}

void Ekf::DropCamera(int camera, std::int64_t t_ns, const std::string& why) {
  for (int i = 0; i < params_.max_landmarks; ++i)
    if (x_.landmarks[static_cast<std::size_t>(i)].active && x_.landmarks[static_cast<std::size_t>(i)].camera == camera)
      RemoveLandmark(i);
  CameraRuntime& cam = cams_[static_cast<std::size_t>(camera)];
  cam.dropped = true;
  cam.last_candidates.clear();
  Log(t_ns, std::string(NameOf(camera)) + ": " + why + ", its landmarks dropped");
}

void Ekf::CameraPose(int camera, Eigen::Matrix3d* R_W_C, Eigen::Vector3d* p_W_C) const {
  const Extrinsics& e = x_.cameras[static_cast<std::size_t>(camera)];
  const Eigen::Matrix3d R_W_B = x_.q_W_B.toRotationMatrix();
  *R_W_C = R_W_B * e.q_B_C.toRotationMatrix();
  *p_W_C = x_.p_W + R_W_B * e.p_B_C;
}

bool Ekf::UpdateLandmark(int slot, const ImagePyramid& pyramid, int camera) {
  LandmarkState& l = x_.landmarks[static_cast<std::size_t>(slot)];
  Track& track = tracks_[static_cast<std::size_t>(slot)];
  const CameraRuntime& cam = cams_[static_cast<std::size_t>(camera)];
  const int k = LandmarkIndex(slot);
  // The patch's warp from the view it was extracted in (held over the
  // iterations); a patch seen at more than twice or half its size
  // (|det W| outside [1/kMaxWarpAreaRatio, kMaxWarpAreaRatio]) no longer matches.
  Eigen::Matrix3d R_W_C;
  Eigen::Vector3d p_W_C;
  CameraPose(camera, &R_W_C, &p_W_C);
  const Eigen::Matrix3d R_C0_C = track.R_W_C0.transpose() * R_W_C;
  Eigen::Matrix2d warp;
  const Eigen::Vector3d p_C0_C = track.R_W_C0.transpose() * (p_W_C - track.p_W_C0);
  if (!PatchWarp(cam.model, l.bearing() / std::max(l.rho, 1e-3), R_C0_C, p_C0_C, &warp) ||
      !(std::abs(warp.determinant()) >= 1.0 / kMaxWarpAreaRatio &&
        std::abs(warp.determinant()) <= kMaxWarpAreaRatio)) {
    if (++track.failures >= params_.max_failures) RemoveLandmark(slot);
    return false;
  }
  const Eigen::Matrix2d P_mm = P_.block<2, 2>(k, k);
  const Eigen::Matrix<double, 3, 2> N = l.Tangent();
  const double nominal_var = cam.params.intensity_sigma * cam.params.intensity_sigma;
  Eigen::Vector2d delta = Eigen::Vector2d::Zero(), r = Eigen::Vector2d::Zero();
  Eigen::Matrix2d H = Eigen::Matrix2d::Zero(), S = Eigen::Matrix2d::Identity();
  PhotometricLinearization lin;
  for (int it = 0; it < params_.max_iterations; ++it) {
    // The iterate μ_i = μ̂ ⊞ δ_i; its Jacobian is taken in μ̂'s tangent (N).
    LandmarkState li = l;
    li.q_mu = ExpQ(N * delta) * l.q_mu;
    Eigen::Vector2d uv;
    Eigen::Matrix2d H_uv;
    if (!ProjectLandmark(cam.model, li, &uv, &H_uv)) {
      RemoveLandmark(slot);  // left the image
      return false;
    }
    lin = LinearizePatch(pyramid, track.patch, uv, warp, params_.patch, cam.params.huber_k);
    if (!lin.valid) break;
    H = lin.A * H_uv;
    // The patch's own misfit, where it exceeds σ_I: model error that
    // grows with the patch's contrast (interpolation across a hot edge).
    const double var = std::max(nominal_var, lin.residual_variance);
    S = H * P_mm * H.transpose() + var * Eigen::Matrix2d::Identity();
    r = -lin.b + H * delta;
    const Eigen::Vector2d next = P_mm * H.transpose() * S.ldlt().solve(r);
    const double step_px = (H_uv * (next - delta)).norm();
    delta = next;
    if (step_px < params_.iteration_tolerance_px) break;
  }
  const bool gated = lin.valid && r.dot(S.ldlt().solve(r)) <= params_.mahalanobis_gate &&
                     lin.gain >= 1.0 / cam.params.max_gain_change && lin.gain <= cam.params.max_gain_change &&
                     lin.mean_abs_residual <= std::max(cam.params.max_mean_abs_residual,
                                                       cam.params.max_relative_residual * track.patch.contrast);
  if (!gated) {
    if (++track.failures >= params_.max_failures) RemoveLandmark(slot);
    return false;
  }
  const Eigen::MatrixXd K = P_.middleCols<2>(k) * H.transpose() * S.inverse();
  x_ = BoxPlus(x_, K * r);
  P_.noalias() -= K * S * K.transpose();
  Symmetrize(P_);
  track.failures = 0;
  ++track.updates;
  const LandmarkState& updated = x_.landmarks[static_cast<std::size_t>(slot)];
  if (!(updated.rho >= params_.min_inverse_depth && updated.rho <= params_.max_inverse_depth)) RemoveLandmark(slot);
  return true;
}

void Ekf::InsertLandmarks(int camera, const cv::Mat& image, const ImagePyramid& pyramid, FrameReport& report) {
  CameraRuntime& cam = cams_[static_cast<std::size_t>(camera)];
  const EntropyMask mask = cam.mask.Update(image);  // every frame: the temporal window
  std::vector<int> free_slots, own;
  std::vector<double> rhos;
  for (int i = 0; i < params_.max_landmarks; ++i) {
    const LandmarkState& l = x_.landmarks[static_cast<std::size_t>(i)];
    if (!l.active) {
      free_slots.push_back(i);
    } else if (l.camera == camera) {
      own.push_back(i);
      rhos.push_back(l.rho);
    }
  }
  // Corners only when enough of the pool is free (or the camera has none):
  // the detector costs more than the mask, and landmarks come in batches.
  // The camera may fill at most its share (its cap less what it holds).
  const bool pool_busy =
      static_cast<double>(free_slots.size()) < params_.detect_free_fraction * params_.max_landmarks && !rhos.empty();
  const int own_room = std::max(0, params_.max_landmarks_per_camera - static_cast<int>(own.size()));
  if (static_cast<int>(free_slots.size()) > own_room) free_slots.resize(static_cast<std::size_t>(own_room));
  if (free_slots.empty() || pool_busy) {
    cam.last_candidates.clear();
    return;
  }
  cv::Mat allowed = mask.PixelMask(image.size());
  for (int i : own) {
    Eigen::Vector2d uv;
    if (cam.model.Project(x_.landmarks[static_cast<std::size_t>(i)].bearing(), &uv))
      cv::circle(allowed, cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y()))),
                 static_cast<int>(cam.params.min_feature_distance_px), cv::Scalar(0), cv::FILLED);
  }
  cam.last_candidates = DetectCorners(image, allowed, corners_, kCameraIds[static_cast<std::size_t>(camera)]);
  std::vector<CornerCandidate> ranked = BestAcrossCameras({cams_[0].last_candidates, cams_[1].last_candidates}, corners_);
  if (ranked.size() > free_slots.size()) ranked.resize(free_slots.size());
  double rho0 = params_.initial_inverse_depth;
  if (!rhos.empty()) {
    std::nth_element(rhos.begin(), rhos.begin() + static_cast<std::ptrdiff_t>(rhos.size() / 2), rhos.end());
    rho0 = rhos[rhos.size() / 2];
  }
  const double f = cam.model.intrinsics().fx;
  std::size_t next_free = 0;
  std::vector<cv::Point2f> taken;
  const double d2_min = cam.params.min_feature_distance_px * cam.params.min_feature_distance_px;
  for (const auto& c : ranked) {
    if (IndexOf(c.camera) != camera) continue;
    bool near = false;  // keep new landmarks apart from each other too
    for (const auto& q : taken) near = near || (c.uv.x - q.x) * (c.uv.x - q.x) + (c.uv.y - q.y) * (c.uv.y - q.y) < d2_min;
    if (near) continue;
    const int slot = free_slots[next_free];
    Track track;
    if (!ExtractPatch(pyramid, Eigen::Vector2d(c.uv.x, c.uv.y), params_.patch, &track.patch)) continue;
    CameraPose(camera, &track.R_W_C0, &track.p_W_C0);
    LandmarkState l;
    l.active = true;
    l.camera = camera;
    l.id = ++next_landmark_id_;
    SetBearing(l, cam.model.Unproject(Eigen::Vector2d(c.uv.x, c.uv.y)));
    l.rho = rho0;
    x_.landmarks[static_cast<std::size_t>(slot)] = l;
    tracks_[static_cast<std::size_t>(slot)] = std::move(track);
    const int k = LandmarkIndex(slot);
    P_.middleRows<3>(k).setZero();
    P_.middleCols<3>(k).setZero();
    const double sb = params_.initial_bearing_sigma_px / f;
    P_(k, k) = P_(k + 1, k + 1) = sb * sb;
    P_(k + 2, k + 2) = params_.initial_inverse_depth_sigma * params_.initial_inverse_depth_sigma;
    taken.push_back(c.uv);
    ++inserted_since_established_;
    ++report.inserted[static_cast<std::size_t>(camera)];
    ++inserted_total_[static_cast<std::size_t>(camera)];
    ++next_free;
  }
  // Taken candidates are not offered again by the next frame of the other camera.
  cam.last_candidates.clear();
}

void Ekf::CheckHealth(std::int64_t t_ns) {
  std::string why;
  const double pos_sigma = std::sqrt(P_.block<3, 3>(kP, kP).diagonal().maxCoeff());
  if (!AllFinite(x_) || !P_.allFinite())
    why = "non-finite state or covariance";
  else if (x_.v_W.norm() > params_.max_speed_m_s)
    why = "speed " + std::to_string(x_.v_W.norm()) + " m/s";
  else if (pos_sigma > params_.max_position_sigma_m)
    why = "position sigma " + std::to_string(pos_sigma) + " m";
  int established = 0;
  for (int i = 0; i < params_.max_landmarks; ++i)
    established += x_.landmarks[static_cast<std::size_t>(i)].active &&
                   tracks_[static_cast<std::size_t>(i)].updates >= params_.established_updates;
  // Enough established landmarks, or too few inserted to tell: not lost.
  const bool enough = established >= params_.min_established_landmarks;
  if (enough) inserted_since_established_ = 0;
  if (enough || inserted_since_established_ < params_.min_established_landmarks) last_established_ns_ = t_ns;
  if (why.empty() && ToSeconds(t_ns - last_established_ns_) > params_.max_unestablished_s)
    why = "fewer than " + std::to_string(params_.min_established_landmarks) + " established landmarks for " +
          std::to_string(ToSeconds(t_ns - last_established_ns_)) + " s";
  if (why.empty()) return;
  last_established_ns_ = t_ns;
  inserted_since_established_ = 0;
  diverged_ = true;
  ++resets_;
  Log(t_ns, "divergence (" + why + "): reset, pose kept, landmarks dropped");
  for (int i = 0; i < params_.max_landmarks; ++i) RemoveLandmark(i);
  if (!AllFinite(x_)) {
    x_.p_W = last_good_.p_W;
    x_.q_W_B = last_good_.q_W_B;
    x_.v_W = last_good_.v_W;
    x_.b_a = last_good_.b_a;
    x_.b_g = last_good_.b_g;
  }
  if (x_.v_W.norm() > params_.max_speed_m_s) x_.v_W.setZero();
  ResetCovariance();
  P_.block<3, 3>(kP, kP).diagonal().setConstant(1.0);
}

void Ekf::ProcessImage(const Image& image) {
  const double cpu0 = ThreadCpuMs();
  const int c = IndexOf(image.camera);
  CameraRuntime& cam = cams_[static_cast<std::size_t>(c)];
  FrameReport report;
  report.camera = image.camera;
  report.stamp_ns = image.t_ns;
  const bool frozen = image.frozen || (cam.last_data.size() == image.data.size() && !image.data.empty() &&
                                       std::memcmp(cam.last_data.data(), image.data.data(), image.data.size()) == 0);
  cam.last_data = image.data;
  if (frozen) {
    if (!cam.suspended) Log(t_ns_, std::string(murk::NameOf(image.camera)) + ": frozen frame, updates suspended");
    cam.suspended = true;
    report.suspended = true;
  } else {
    if (cam.suspended) Log(t_ns_, std::string(murk::NameOf(image.camera)) + ": frames move again, updates resumed");
    if (cam.dropped) Log(t_ns_, std::string(murk::NameOf(image.camera)) + ": frames again after a dropout, new landmarks");
    cam.suspended = false;
    cam.dropped = false;
    cam.last_active_ns = t_ns_;
    const cv::Mat img = MatOf(image);
    const ImagePyramid pyramid(img, params_.patch.last_level + 1, params_.patch.first_level);
    for (int i = 0; i < params_.max_landmarks; ++i) {
      const LandmarkState& l = x_.landmarks[static_cast<std::size_t>(i)];
      if (!l.active || l.camera != c) continue;
      if (UpdateLandmark(i, pyramid, c))
        ++report.tracked[static_cast<std::size_t>(c)];
      else
        ++report.rejected;
    }
    InsertLandmarks(c, img, pyramid, report);
  }
  for (int o = 0; o < kCameras; ++o) {
    CameraRuntime& other = cams_[static_cast<std::size_t>(o)];
    if (other.enabled && !other.dropped && ToSeconds(t_ns_ - other.last_active_ns) > other.params.max_inactive_s)
      DropCamera(o, t_ns_, "no usable frame for " + std::to_string(ToSeconds(t_ns_ - other.last_active_ns)) + " s");
  }
  CheckHealth(t_ns_);
  if (!diverged_ || AllFinite(x_)) last_good_ = x_;
  for (const auto& l : x_.landmarks)
    if (l.active) ++report.active[static_cast<std::size_t>(l.camera)];
  report.odometry = Estimate();
  report.d_optimality = DOptimality(report.odometry.pose_covariance);
  report.update_ms = ThreadCpuMs() - cpu0;
  reports_.push_back(std::move(report));
}

void Ekf::ReinitializeInAir(std::int64_t t_ns) {
  for (int i = 0; i < params_.max_landmarks; ++i) RemoveLandmark(i);
  ResetCovariance();
  P_.block<3, 3>(kP, kP).diagonal().setConstant(0.3 * 0.3);
  P_.block<3, 3>(kV, kV).diagonal().setConstant(0.3 * 0.3);
  last_established_ns_ = t_ns;
  inserted_since_established_ = 0;
  Log(t_ns, "in-air re-initialisation: pose kept, landmarks dropped");
}

std::vector<FrameReport> Ekf::TakeReports() {
  std::vector<FrameReport> out;
  out.swap(reports_);
  return out;
}

std::vector<FilterEvent> Ekf::TakeEvents() {
  std::vector<FilterEvent> out;
  out.swap(events_);
  return out;
}

}  // namespace murk::estimator
