#include "estimator/ekf.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "estimator/state_helper.h"
#include "models/cpu_clock.h"

namespace murk::estimator {
namespace {

const char* NameOf(int c) { return murk::NameOf(kCameraIds[static_cast<std::size_t>(c)]); }

cv::Mat MatOf(const Image& image) {
  const int type = image.format == Image::Format::kMono16 ? CV_16U : CV_8U;
  return cv::Mat(image.height, image.width, type, const_cast<std::uint8_t*>(image.data.data()));
}

std::array<CameraModel, kCameras> ModelsOf(const RigCalibration& rig) {
  return {CameraModel(rig.visible.intrinsics), CameraModel(rig.thermal.intrinsics)};
}

// The rate and specific force held over (a.t, b.t]: the mean of its two samples.
ImuSample Held(const ImuSample& a, const ImuSample& b) {
  ImuSample held = b;
  held.omega_B = 0.5 * (b.omega_B + a.omega_B);
  held.f_B = 0.5 * (b.f_B + a.f_B);
  return held;
}

}  // namespace

double DOptimality(const Eigen::MatrixXd& covariance) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success) return 0.0;
  double log_det = 0.0;
  for (int i = 0; i < covariance.rows(); ++i) log_det += 2.0 * std::log(llt.matrixL()(i, i));
  return std::exp(log_det / static_cast<double>(covariance.rows()));
}

Ekf::Ekf(const EkfParams& params, const RigCalibration& rig, const ImuNoiseParams& imu, const EntropyMaskConfig& mask,
         const CornerParams& corners, const Eigen::Vector3d& start_p_W, double start_yaw_rad)
    : params_(params),
      imu_(imu),
      start_p_W_(start_p_W),
      start_yaw_(start_yaw_rad),
      features_(params, ModelsOf(rig), mask, corners),
      health_(params),
      standstill_(params.zero_velocity) {
  noise_.imu = imu;
  noise_.extrinsic_rotation_rad_rts = params.extrinsic_rotation_walk;
  noise_.extrinsic_translation_m_rts = params.extrinsic_translation_walk;
  noise_.bearing_rad_rts = params.bearing_walk;
  noise_.inverse_depth_rts = params.inverse_depth_walk;
  for (int c = 0; c < kCameras; ++c)
    noise_.time_offset_s_rts[static_cast<std::size_t>(c)] =
        CameraParamsOf(params, c).estimate_time_offset ? params.time_offset_walk_s_rts : 0.0;
  auto setup = [&](int c, bool enabled, const CameraIntrinsics& k, const CameraMount& mount,
                   const EkfCameraParams& p) {
    CameraRuntime& cam = cams_[static_cast<std::size_t>(c)];
    cam.enabled = enabled;
    cam.model = CameraModel(k);
    cam.params = p;
    x_.cameras[static_cast<std::size_t>(c)].time_offset_s = mount.time_offset_s;  // the rig's belief
    const Eigen::Isometry3d T = mount.T_B_C();
    x_.cameras[static_cast<std::size_t>(c)].q_B_C = Eigen::Quaterniond(T.rotation()).normalized();
    x_.cameras[static_cast<std::size_t>(c)].p_B_C = T.translation();
  };
  setup(0, rig.visible.enabled, rig.visible.intrinsics, rig.visible.mount, params.visible);
  setup(1, rig.thermal.enabled, rig.thermal.intrinsics, rig.thermal.mount, params.thermal);
  x_.landmarks.assign(static_cast<std::size_t>(params.max_landmarks), LandmarkState{});
  P_ = Eigen::MatrixXd::Zero(x_.dim(), x_.dim());
}

void Ekf::Log(std::int64_t t_ns, const std::string& text) { events_.push_back({t_ns, text}); }

void Ekf::Initialize(std::int64_t t_ns) {
  rest_noise_ = MeasureRestNoise(init_samples_);
  std::vector<std::string> why;
  imu_ = CheckImuNoise(imu_, rest_noise_, params_.imu_noise_max_rest_ratio, &why);
  noise_.imu = imu_;
  for (const std::string& line : why) Log(t_ns, "IMU noise: " + line);
  Log(t_ns, InitializeStatic(init_samples_, start_p_W_, start_yaw_, params_, imu_, x_, P_));
  t_ns_ = t_ns;
  initialized_ = true;
  health_.Restart(t_ns);
  for (auto& cam : cams_) cam.last_active_ns = t_ns;
  held_ = *last_sample_;
  init_samples_.clear();
  output_stale_ = true;
}


void Ekf::AddImu(const ImuSample& sample) {
  if (!initialized_) {
    init_samples_.push_back(sample);
    if (ToSeconds(sample.t_ns - init_samples_.front().t_ns) >= params_.init_duration_s) Initialize(sample.t_ns);
    last_sample_ = sample;
    return;
  }
  const std::int64_t latest = imu_buffer_.empty() ? last_sample_->t_ns : imu_buffer_.back().t_ns;
  if (sample.t_ns <= latest) return;
  imu_buffer_.push_back(sample);
  AdvanceCore(sample.t_ns - ToNanoseconds(CoreLagS()));
  UpdateOutput();
}

double Ekf::CoreLagS() const {
  double offset = 0.0;
  for (int c = 0; c < kCameras; ++c) {
    if (!cams_[static_cast<std::size_t>(c)].enabled) continue;
    const int k = TimeOffsetIndex(c);
    offset = std::max(offset, x_.cameras[static_cast<std::size_t>(c)].time_offset_s + 3.0 * std::sqrt(P_(k, k)));
  }
  return std::min(params_.max_core_lag_s, params_.max_image_delay_s + offset);
}

void Ekf::AdvanceCore(std::int64_t t_ns) {
  while (!imu_buffer_.empty() && imu_buffer_.front().t_ns <= t_ns) {
    const ImuSample sample = imu_buffer_.front();
    imu_buffer_.pop_front();
    imu_history_.push_back(sample);
    while (imu_history_.front().t_ns < sample.t_ns - ToNanoseconds(params_.max_core_lag_s)) imu_history_.pop_front();
    const ImuSample held = Held(*last_sample_, sample);
    held_ = held;
    const double dt = ToSeconds(sample.t_ns - last_sample_->t_ns);
    imu_window_.Add(sample.omega_B, sample.f_B, dt);
    for (ImuWindow& w : camera_windows_) w.Add(sample.omega_B, sample.f_B, dt);
    for (auto next = NextImage(); next != queue_.end() && ExposureNs(*next) <= sample.t_ns; next = NextImage()) {
      PropagateTo(ExposureNs(*next), held);
      ProcessImage(*next);
      queue_.erase(next);
    }
    PropagateTo(sample.t_ns, held);
    last_sample_ = sample;
    // The output went through this interval as the core just did (or restarts).
    if (output_steps_ > 0) --output_steps_; else output_stale_ = true;
  }
}

RateHistory Ekf::RatesAroundCore() const {
  RateHistory h;
  const std::size_t n = imu_history_.size() + imu_buffer_.size();
  if (n < 2) return h;
  auto at = [&](std::size_t i) -> const ImuSample& {
    return i < imu_history_.size() ? imu_history_[i] : imu_buffer_[i - imu_history_.size()];
  };
  h.bounds_s.reserve(n);
  h.omega_B.reserve(n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    h.bounds_s.push_back(ToSeconds(at(i).t_ns - t_ns_));
    if (i > 0) h.omega_B.push_back(Held(at(i - 1), at(i)).omega_B - x_.b_g);
  }
  return h;
}

std::deque<Image>::iterator Ekf::NextImage() {
  return std::min_element(queue_.begin(), queue_.end(),
                          [&](const Image& a, const Image& b) { return ExposureNs(a) < ExposureNs(b); });
}

void Ekf::UpdateOutput() {
  if (output_stale_) {
    output_.p_W = x_.p_W;
    output_.v_W = x_.v_W;
    output_.q_W_B = x_.q_W_B;
    output_.b_a = x_.b_a;
    output_.b_g = x_.b_g;
    output_.cameras = x_.cameras;
    output_steps_ = 0;
    output_stale_ = false;
  }
  // Propagate, mean only and without landmarks (the robot's mean does not
  // depend on them): the same steps the core will take.
  for (; output_steps_ < imu_buffer_.size(); ++output_steps_) {
    const ImuSample& prev = output_steps_ == 0 ? *last_sample_ : imu_buffer_[output_steps_ - 1];
    const ImuSample& next = imu_buffer_[output_steps_];
    const ImuSample held = Held(prev, next);
    output_ = Propagate(output_, held.omega_B, held.f_B, ToSeconds(next.t_ns - prev.t_ns));
  }
}

std::int64_t Ekf::ExposureNs(const Image& image) const {
  return image.t_ns - ToNanoseconds(x_.cameras[static_cast<std::size_t>(IndexOf(image.camera))].time_offset_s);
}

void Ekf::AddImage(const Image& image) {
  const int c = IndexOf(image.camera);
  if (!initialized_ || !cams_[static_cast<std::size_t>(c)].enabled) return;
  const std::int64_t t_exp = ExposureNs(image);
  if (t_exp < t_ns_) {
    ++skipped_late_;
    char text[200];
    std::snprintf(text, sizeof text,
                  "%s: image older than the filter, skipped (exposure %.1f ms before the core, which lags the IMU "
                  "by %.1f ms, at most max_core_lag_s %.0f ms)",
                  murk::NameOf(image.camera), 1e3 * ToSeconds(t_ns_ - t_exp), 1e3 * CoreLagS(),
                  1e3 * params_.max_core_lag_s);
    Log(image.t_ns, text);
    return;
  }
  if (t_exp == t_ns_ && queue_.empty()) {
    ProcessImage(image);
    UpdateOutput();
    return;
  }
  auto it = std::upper_bound(queue_.begin(), queue_.end(), t_exp,
                             [&](std::int64_t t, const Image& im) { return t < ExposureNs(im); });
  queue_.insert(it, image);
}

void Ekf::PropagateTo(std::int64_t t_ns, const ImuSample& held) {
  if (t_ns <= t_ns_) return;
  const std::array<bool, kCameras> online = {cams_[0].params.estimate_extrinsics, cams_[1].params.estimate_extrinsics};
  PropagateMeanAndCovariance(x_, P_, held.omega_B, held.f_B, ToSeconds(t_ns - t_ns_), noise_, online, &transition_,
                             &F_P_);
  t_ns_ = t_ns;
}

namespace {

Odometry OdometryOf(std::int64_t t_ns, const FilterState& x, const std::optional<ImuSample>& sample,
                    const Eigen::MatrixXd& P) {
  Odometry o;
  o.t_ns = t_ns;
  o.p_W_B = x.p_W;
  o.q_W_B = x.q_W_B;
  o.v_W = x.v_W;
  if (sample) o.omega_B = sample->omega_B - x.b_g;
  o.pose_covariance.topLeftCorner<3, 3>() = P.block<3, 3>(kP, kP);
  o.pose_covariance.topRightCorner<3, 3>() = P.block<3, 3>(kP, kTheta);
  o.pose_covariance.bottomLeftCorner<3, 3>() = P.block<3, 3>(kTheta, kP);
  o.pose_covariance.bottomRightCorner<3, 3>() = P.block<3, 3>(kTheta, kTheta);
  o.velocity_covariance = P.block<3, 3>(kV, kV);
  return o;
}

}  // namespace

Odometry Ekf::CoreOdometry() const { return OdometryOf(t_ns_, x_, last_sample_, P_); }

Odometry Ekf::Estimate() const {
  if (!initialized_ || imu_buffer_.empty()) return CoreOdometry();
  return OdometryOf(imu_buffer_.back().t_ns, output_, imu_buffer_.back(), P_);
}

void Ekf::DropCamera(int camera, std::int64_t t_ns, const std::string& why) {
  features_.DropCamera(camera, x_, P_);
  cams_[static_cast<std::size_t>(camera)].dropped = true;
  Log(t_ns, std::string(NameOf(camera)) + ": " + why + ", its landmarks dropped");
}

void Ekf::CheckHealth(std::int64_t t_ns, int inserted) {
  const std::string why = health_.Check(t_ns, x_, P_, features_.Established(x_), inserted);
  if (why.empty()) return;
  diverged_ = true;
  ++resets_;
  reset_events_.push_back({t_ns, why});
  Log(t_ns, "divergence (" + why + "): reset, pose kept, landmarks dropped");
  features_.RemoveAll(x_, P_);
  if (!AllFinite(x_)) {
    x_.p_W = last_good_.p_W;
    x_.q_W_B = last_good_.q_W_B;
    x_.v_W = last_good_.v_W;
    x_.b_a = last_good_.b_a;
    x_.b_g = last_good_.b_g;
  }
  if (x_.v_W.norm() > params_.max_speed_m_s) x_.v_W.setZero();
  ResetCovariance(params_, P_);
  InflatePosition(1.0, P_);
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
    std::vector<LandmarkPixel> pixels;  // of the updated landmarks, for the standstill detector
    const RateHistory rates = RatesAroundCore();
    for (int i = 0; i < params_.max_landmarks; ++i) {
      if (!x_.landmarks[static_cast<std::size_t>(i)].active || x_.landmarks[static_cast<std::size_t>(i)].camera != c)
        continue;
      const UpdateOutcome outcome =
          UpdateLandmark(params_, cam.model, i, pyramid, features_.track(i).view, held_.omega_B - x_.b_g, rates, x_, P_);
      // The landmark after the update (which may give x_ new storage: no
      // reference from before it is valid).
      const LandmarkState& l = x_.landmarks[static_cast<std::size_t>(i)];
      LandmarkPixel pixel{l.id, Eigen::Vector2d::Zero()};
      const bool seen = outcome == UpdateOutcome::kUpdated && ProjectLandmark(cam.model, l, &pixel.uv);
      features_.Record(i, outcome, x_, P_);
      if (outcome == UpdateOutcome::kUpdated)
        ++report.tracked[static_cast<std::size_t>(c)];
      else
        ++report.rejected;
      if (seen) pixels.push_back(pixel);
    }
    report.landmarks = pixels;
    DetectStandstill(c, std::move(pixels), &report);
    report.inserted[static_cast<std::size_t>(c)] = features_.Insert(c, img, pyramid, held_.omega_B - x_.b_g, x_, P_);
  }
  cam.tracked_last = report.tracked[static_cast<std::size_t>(c)];
  for (int o = 0; o < kCameras; ++o) {
    CameraRuntime& other = cams_[static_cast<std::size_t>(o)];
    if (other.enabled && !other.dropped && ToSeconds(t_ns_ - other.last_active_ns) > other.params.max_inactive_s)
      DropCamera(o, t_ns_, "no usable frame for " + std::to_string(ToSeconds(t_ns_ - other.last_active_ns)) + " s");
  }
  CheckHealth(t_ns_, report.inserted[static_cast<std::size_t>(c)]);
  if (!diverged_ || AllFinite(x_)) last_good_ = x_;
  for (const auto& l : x_.landmarks)
    if (l.active) ++report.active[static_cast<std::size_t>(l.camera)];
  report.odometry = CoreOdometry();
  report.time_offset_s = x_.cameras[static_cast<std::size_t>(c)].time_offset_s;
  report.time_offset_sigma_s = std::sqrt(P_(TimeOffsetIndex(c), TimeOffsetIndex(c)));
  output_stale_ = true;
  report.d_optimality = DOptimality(report.odometry.pose_covariance);
  report.update_ms = ThreadCpuMs() - cpu0;
  reports_.push_back(std::move(report));
}

void Ekf::DetectStandstill(int camera, std::vector<LandmarkPixel> pixels, FrameReport* report) {
  ImuWindow& window = camera_windows_[static_cast<std::size_t>(camera)];
  const StillnessEvidence e = standstill_.AddFrame(camera, std::move(pixels), window, x_.b_g);
  window.Clear();
  report->pixel_motion_px = e.pixel_motion_px;
  const ZeroVelocityParams& zv = params_.zero_velocity;
  if (e.moving(zv.min_landmarks)) has_moved_ = true;
  const bool stationary = zv.enabled && standstill_.stationary() && !(zv.until_first_motion && has_moved_);
  if (stationary != stationary_) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "zero-velocity update %s: pixel motion %.3f px over %d landmarks, rate %.4f rad/s, accel std %.3f m/s2",
                  stationary ? "engaged" : "disengaged", e.pixel_motion_px, e.landmarks, e.rate_rad_s,
                  e.accel_std_m_s2);
    Log(t_ns_, text);
    stationary_ = stationary;
  }
  if (stationary) ZeroVelocityUpdate(zv, imu_.gyro_noise_density_rad_s_rthz, imu_window_, x_, P_);
  report->zero_velocity = stationary;
  imu_window_.Clear();
}

void Ekf::ReinitializeInAir(std::int64_t t_ns) {
  if (!initialized_) return;
  int dropped = 0;
  for (const auto& l : x_.landmarks) dropped += l.active;
  features_.RemoveAll(x_, P_);
  InflateForReinitialization(params_, P_);
  health_.Restart(t_ns_);
  for (auto& cam : cams_) cam.last_active_ns = t_ns_;
  ++reinitializations_;
  output_stale_ = true;
  UpdateOutput();
  char text[200];
  std::snprintf(text, sizeof text,
                "in-air re-initialisation: pose and velocity kept (position sigma %.2f m), %d landmarks dropped",
                position_sigma_m(), dropped);
  Log(t_ns, text);
}

int Ekf::tracked_last() const {
  int n = 0;
  for (const auto& cam : cams_)
    if (cam.enabled && t_ns_ - cam.last_active_ns <= ToNanoseconds(cam.params.max_inactive_s)) n += cam.tracked_last;
  return n;
}

double Ekf::position_sigma_m() const { return std::sqrt(P_.block<3, 3>(kP, kP).diagonal().maxCoeff()); }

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
