#include "harness/estimator_score.h"

#include <algorithm>
#include <cmath>

#include "models/quantile.h"

namespace murk {
namespace {

using Json = nlohmann::ordered_json;

Json ToJson(const EstimatorMetrics::Number& v) { return v && std::isfinite(*v) ? Json(*v) : Json(); }

// A finite value, or none.
EstimatorMetrics::Number Finite(double v) {
  return std::isfinite(v) ? EstimatorMetrics::Number(v) : std::nullopt;
}

// The estimated path's extent (max − min per axis), length and start-to-end
// distance: what a run without ground truth can say of its drift.
Json PathJson(const Trajectory& path) {
  if (path.empty()) return Json();
  Eigen::Vector3d lo = path.front().p, hi = path.front().p;
  double length = 0.0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    lo = lo.cwiseMin(path[i].p);
    hi = hi.cwiseMax(path[i].p);
    if (i > 0) length += (path[i].p - path[i - 1].p).norm();
  }
  const Eigen::Vector3d extent = hi - lo;
  return {{"extent_m", {extent.x(), extent.y(), extent.z()}},
          {"length_m", length},
          {"start_to_end_m", (path.back().p - path.front().p).norm()}};
}

Json ImuNoiseJson(const ImuNoiseParams& n) {
  return {{"accelerometer_noise_density", n.accel_noise_density_m_s2_rthz},
          {"gyroscope_noise_density", n.gyro_noise_density_rad_s_rthz},
          {"accelerometer_random_walk", n.accel_random_walk_m_s3_rthz},
          {"gyroscope_random_walk", n.gyro_random_walk_rad_s2_rthz}};
}

}  // namespace

drivers::GroundTruthSample TruthBetween(const drivers::GroundTruthSample& a, const drivers::GroundTruthSample& b,
                                        std::int64_t t_ns) {
  const double s = static_cast<double>(t_ns - a.state.t_ns) /
                   static_cast<double>(std::max<std::int64_t>(1, b.state.t_ns - a.state.t_ns));
  drivers::GroundTruthSample g = a;
  g.state.t_ns = t_ns;
  g.state.p_W_B = a.state.p_W_B + s * (b.state.p_W_B - a.state.p_W_B);
  g.state.q_W_B = a.state.q_W_B.slerp(s, b.state.q_W_B);
  g.gyro_bias = a.gyro_bias + s * (b.gyro_bias - a.gyro_bias);
  g.accel_bias = a.accel_bias + s * (b.accel_bias - a.accel_bias);
  return g;
}

Json EstimatorMetrics::ToJson() const {
  using murk::ToJson;
  Json m;
  m["final_position_error_m"] = ToJson(final_position_error_m);
  m["max_position_error_m"] = ToJson(max_position_error_m);
  m["ate_rmse_m"] = ToJson(ate_rmse_m);
  m["distance_m"] = ToJson(distance_m);
  m["drift_percent"] = ToJson(drift_percent);
  m["nees_position_mean"] = ToJson(nees_position_mean);
  m["gravity_error_deg"] = ToJson(gravity_error_deg);
  m["gyro_bias_error_rad_s"] = ToJson(gyro_bias_error_rad_s);
  for (int c = 0; c < kCameraCount; ++c)
    m[std::string("frames_") + NameOf(kCameraIds[static_cast<std::size_t>(c)])] = frames[static_cast<std::size_t>(c)];
  m["frames_skipped_late"] = frames_skipped_late;
  m["features_inserted"] = features_inserted;
  for (int c = 0; c < kCameraCount; ++c)
    m[std::string("features_inserted_") + NameOf(kCameraIds[static_cast<std::size_t>(c)])] =
        features_inserted_by_camera[static_cast<std::size_t>(c)];
  m["dopt_final"] = ToJson(dopt_final);
  m["track_length_median"] = ToJson(track_length_median);
  m["estimator_cpu_fraction"] = estimator_cpu_fraction;
  m["estimator_cpu_s"] = estimator_cpu_s;
  m["estimator_ms_per_frame_mean"] = ToJson(estimator_ms_per_frame_mean);
  m["estimator_ms_p99"] = ToJson(estimator_ms_p99);
  m["diverged"] = diverged;
  m["resets"] = resets;
  Json events = Json::array();
  for (const auto& [t, cause] : reset_events) events.push_back({{"t", t}, {"cause", cause}});
  m["reset_events"] = events;
  m["reinitializations"] = reinitializations;
  const std::pair<const char*, const PerCamera*> per_camera[] = {
      {"time_offset_ms_", &time_offset_ms},
      {"time_offset_sigma_ms_", &time_offset_sigma_ms},
      {"time_offset_error_ms_", &time_offset_error_ms},
      {"extrinsic_rotation_error_deg_", &extrinsic_rotation_error_deg},
      {"landmark_pixel_error_p50_", &landmark_pixel_error_p50}};
  for (const auto& [key, values] : per_camera)
    for (int c = 0; c < kCameraCount; ++c)
      m[key + std::string(NameOf(kCameraIds[static_cast<std::size_t>(c)]))] =
          ToJson((*values)[static_cast<std::size_t>(c)]);
  m["landmark_inverse_depth_error_p50"] = ToJson(landmark_inverse_depth_error_p50);
  m["path"] = path;
  m["imu_noise_calibration"] = imu_noise_calibration;
  m["imu_noise_at_rest"] = imu_noise_at_rest;
  m["imu_noise_used"] = imu_noise_used;
  return m;
}

void EstimatorScore::OnMessage(const SensorMessage& message, const estimator::Ekf&) {
  if (const Image* im = std::get_if<Image>(&message)) ++frames_[static_cast<std::size_t>(IndexOf(im->camera))];
}

void EstimatorScore::OnEstimate(const Odometry& o, const estimator::Ekf&) {
  estimate_.push_back({ToSeconds(o.t_ns), o.p_W_B, o.q_W_B});
  if (estimate_.size() == 1) first_estimate_ns_ = o.t_ns;
  last_estimate_ns_ = o.t_ns;
  if (!truth_at_) return;
  const std::optional<drivers::GroundTruthSample> g = truth_at_(o.t_ns);
  if (!g) return;
  max_error_m_ = std::max(max_error_m_, (o.p_W_B - g->state.p_W_B).norm());
  if (estimate_.size() == 1) gravity_error_deg_ = TiltBetweenDeg(o.q_W_B, g->state.q_W_B);
  scored_estimate_ = true;
}

void EstimatorScore::OnReport(const estimator::FrameReport& r, const estimator::Ekf&) {
  latest_error_m_ = latest_nees_ = NAN;
  if (const std::optional<drivers::GroundTruthSample> g = truth_at_ ? truth_at_(r.odometry.t_ns) : std::nullopt) {
    latest_error_m_ = (r.odometry.p_W_B - g->state.p_W_B).norm();
    latest_nees_ = PositionNees(r.odometry.p_W_B, g->state.p_W_B, r.odometry.pose_covariance.topLeftCorner<3, 3>());
    if (std::isfinite(latest_nees_)) {
      nees_sum_ += latest_nees_;
      ++nees_count_;
    }
  }
  update_ms_.push_back(r.update_ms);
  dopt_last_ = r.d_optimality;
}

EstimatorMetrics EstimatorScore::Finish(const estimator::FilterSession& session, const ImuNoiseParams& believed_imu,
                                        const std::vector<double>& track_lengths) const {
  const estimator::Ekf& ekf = session.filter();
  EstimatorMetrics m;
  const bool up = ekf.initialized() && !estimate_.empty();
  // Against the truth.
  if (up && truth_at_) {
    const Odometry o = ekf.Estimate();
    if (const std::optional<drivers::GroundTruthSample> g = truth_at_(o.t_ns)) {
      m.final_position_error_m = (o.p_W_B - g->state.p_W_B).norm();
      if (g->biases_known) m.gyro_bias_error_rad_s = (ekf.state().b_g - g->gyro_bias).norm();
    }
  }
  if (up && !truth_.empty()) {
    double distance = 0.0;
    for (std::size_t k = 1; k < truth_.size(); ++k)
      if (truth_ns_[k] >= first_estimate_ns_ && truth_ns_[k] <= last_estimate_ns_)
        distance += (truth_[k].p - truth_[k - 1].p).norm();
    m.distance_m = distance;
    if (m.final_position_error_m && distance >= 1.0) m.drift_percent = 100.0 * *m.final_position_error_m / distance;
    m.ate_rmse_m = Finite(AbsoluteTrajectoryError(truth_, estimate_));
  }
  if (scored_estimate_) {
    m.max_position_error_m = max_error_m_;
    m.gravity_error_deg = gravity_error_deg_;
  }
  if (nees_count_ > 0) m.nees_position_mean = nees_sum_ / nees_count_;
  // The filter's own.
  m.frames = frames_;
  m.frames_skipped_late = ekf.skipped_late();
  for (int c = 0; c < kCameraCount; ++c) m.features_inserted_by_camera[static_cast<std::size_t>(c)] = ekf.inserted_total(c);
  m.features_inserted = ekf.inserted_total(0) + ekf.inserted_total(1);
  m.dopt_final = dopt_last_;
  if (!track_lengths.empty()) m.track_length_median = Statistics(track_lengths).median;  // numpy's median
  m.estimator_cpu_s = 1e-3 * session.cpu_ms();
  const double run_s = ToSeconds(last_estimate_ns_ - first_estimate_ns_);
  m.estimator_cpu_fraction = run_s > 0 ? m.estimator_cpu_s / run_s : 0.0;
  if (!update_ms_.empty()) {
    double sum = 0.0;
    for (double v : update_ms_) sum += v;
    m.estimator_ms_per_frame_mean = sum / static_cast<double>(update_ms_.size());
    m.estimator_ms_p99 = Quantile(update_ms_, 0.99);
  }
  m.diverged = ekf.diverged();
  m.resets = ekf.resets();
  for (const estimator::ResetEvent& r : ekf.reset_events()) m.reset_events.emplace_back(ToSeconds(r.t_ns - t0_ns_), r.cause);
  m.reinitializations = ekf.reinitializations();
  for (int c = 0; c < kCameraCount; ++c) {
    if (!ekf.initialized() || frames_[static_cast<std::size_t>(c)] == 0) continue;
    const int k = estimator::TimeOffsetIndex(c);
    m.time_offset_ms[static_cast<std::size_t>(c)] = 1e3 * ekf.state().cameras[static_cast<std::size_t>(c)].time_offset_s;
    m.time_offset_sigma_ms[static_cast<std::size_t>(c)] = Finite(1e3 * std::sqrt(ekf.covariance()(k, k)));
  }
  m.path = PathJson(estimate_);
  m.imu_noise_calibration = ImuNoiseJson(believed_imu);
  m.imu_noise_at_rest = {{"accelerometer_noise_density", ekf.rest_noise().accel_m_s2_rthz},
                         {"gyroscope_noise_density", ekf.rest_noise().gyro_rad_s_rthz}};
  m.imu_noise_used = ImuNoiseJson(ekf.imu_noise());
  return m;
}

}  // namespace murk
