#include "scenarios/estimator_run.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "controller/attitude_controller.h"
#include "scenarios/estimator_files.h"
#include "scenarios/trajectory_metrics.h"

namespace murk {
namespace {

constexpr std::size_t kMaxPendingFrames = 16;

}  // namespace

nlohmann::ordered_json EstimatorMetrics::ToJson() const {
  return {{"final_position_error_m", final_position_error_m},
          {"distance_m", distance_m},
          {"drift_percent", drift_percent},
          {"ate_rmse_m", ate_rmse_m},
          {"nees_position_mean", nees_position_mean},
          {"features_inserted", features_inserted},
          {"features_inserted_visible", features_inserted_visible},
          {"features_inserted_thermal", features_inserted_thermal},
          {"dopt_final", dopt_final},
          {"track_length_median", track_length_median},
          {"estimator_cpu_fraction", estimator_cpu_fraction},
          {"estimator_cpu_s", estimator_cpu_s},
          {"estimator_ms_p99", estimator_ms_p99},
          {"diverged", diverged},
          {"resets", resets},
          {"time_offset_error_ms_visible", time_offset_error_ms_visible},
          {"time_offset_error_ms_thermal", time_offset_error_ms_thermal},
          {"extrinsic_rotation_error_deg_visible", extrinsic_rotation_error_deg_visible},
          {"extrinsic_rotation_error_deg_thermal", extrinsic_rotation_error_deg_thermal},
          {"landmark_pixel_error_p50_visible", landmark_pixel_error_p50_visible},
          {"landmark_pixel_error_p50_thermal", landmark_pixel_error_p50_thermal},
          {"landmark_inverse_depth_error_p50", landmark_inverse_depth_error_p50}};
}

EstimatorRun::EstimatorRun(const Scenario& scenario, const VehicleState& start, const std::filesystem::path& folder)
    : session_(scenario.params.estimator, scenario.BelievedRig(), scenario.BelievedImu(), start.p_W_B,
               controller::YawOf(start.q_W_B)),
      T_B_C_{scenario.params.sensors.visible.mount.T_B_C(), scenario.params.sensors.thermal.mount.T_B_C()},
      time_offsets_s_{scenario.params.sensors.visible.mount.time_offset_s,
                      scenario.params.sensors.thermal.mount.time_offset_s},
      landmark_truth_({CameraModel(scenario.params.sensors.visible.intrinsics),
                       CameraModel(scenario.params.sensors.thermal.intrinsics)}),
      folder_(folder) {
  tum_ = OpenForWriting(folder / "estimate.tum");
  csv_ = OpenForWriting(folder / "estimator.csv");
  log_ = OpenForWriting(folder / "estimator.log");
  landmarks_ = OpenForWriting(folder / "landmarks.csv");
  std::fputs("#timestamp [ns],camera,id,rho [m^-1],sigma_rho [m^-1],true_rho [m^-1],u [px],v [px],u_true [px],v_true [px]\n",
             landmarks_.get());
  WriteTumHeader(tum_.get());
  WriteEstimatorCsvHeader(csv_.get());
  session_.AddSink(this);
}

EstimatorRun::~EstimatorRun() = default;

std::vector<sim::CameraFrame> EstimatorRun::OnStep(StepEvents& ev) {
  for (const controller::SafetyEvent& e : ev.safety)
    std::fprintf(log_.get(), "%.6f safety monitor: %s -> %s: %s; %s\n", ToSeconds(e.t_ns), controller::ToString(e.from),
                 controller::ToString(e.to), e.cause.c_str(), e.action.c_str());
  std::vector<sim::CameraFrame> formed;
  // A frame goes to the filter only when the filter's core is about to need
  // it (FilterSession::ImageDueNs, less one IMU interval of margin), so that
  // its lane may still be forming it while the physics and the filter go on.
  auto take = [&](sim::PendingFrame& p, bool for_filter) {
    sim::CameraFrame f = p.frame.get();
    if (for_filter) {
      pending_depths_.push_back({IndexOf(f.image.camera), f.image.t_ns, f.exposure_ns, f.depth_m});
      if (pending_depths_.size() > kMaxPendingFrames) pending_depths_.pop_front();  // a filter that reports nothing
      session_.Push(f.image);
    }
    formed.push_back(std::move(f));
  };
  if (ev.reinitialize_filter) session_.Reinitialize(ev.imu ? ev.imu->t_ns : last_imu_ns_);
  // The truth first: the reports the sample brings are scored against it.
  if (ev.groundtruth) {
    const VehicleState& s = ev.groundtruth->truth.state;
    recent_truth_.push_back(*ev.groundtruth);
    truth_.push_back({ToSeconds(s.t_ns), s.p_W_B, s.q_W_B});
    if (recent_truth_.size() > 64) recent_truth_.pop_front();
  }
  if (ev.imu) {
    constexpr std::int64_t kMargin_ns = 5'000'000;
    for (auto p = waiting_.begin(); p != waiting_.end();) {
      if (session_.ImageDueNs(p->camera, p->stamp_ns) - kMargin_ns > ev.imu->t_ns) {
        ++p;
        continue;
      }
      take(*p, true);
      p = waiting_.erase(p);
    }
    session_.Push(*ev.imu);
    last_imu_ns_ = ev.imu->t_ns;
  }
  const estimator::Ekf& ekf = session_.filter();
  for (sim::PendingFrame& p : ev.forming) {
    if (ekf.initialized()) waiting_.push_back(std::move(p));
    else take(p, false);  // before the filter is up: not for it
  }
  ev.forming.clear();
  if (ev.groundtruth && ekf.initialized()) {
    const VehicleState& s = ev.groundtruth->truth.state;
    if (last_true_p_) distance_m_ += (s.p_W_B - *last_true_p_).norm();
    last_true_p_ = s.p_W_B;
    last_truth_ = s;
  }
  return formed;
}

void EstimatorRun::OnEstimate(const Odometry& o, const estimator::Ekf&) {
  WriteTumRow(tum_.get(), o.t_ns, o.p_W_B, o.q_W_B);
  estimate_.push_back({ToSeconds(o.t_ns), o.p_W_B, o.q_W_B});
  if (!first_estimate_ns_) first_estimate_ns_ = o.t_ns;
  run_s_ = ToSeconds(o.t_ns - *first_estimate_ns_);
}

void EstimatorRun::OnEvent(const estimator::FilterEvent& e) {
  std::fprintf(log_.get(), "%.6f %s\n", ToSeconds(e.t_ns), e.text.c_str());
}

std::vector<sim::CameraFrame> EstimatorRun::Drain() {
  std::vector<sim::CameraFrame> formed;
  for (sim::PendingFrame& p : waiting_) formed.push_back(p.frame.get());
  waiting_.clear();
  return formed;
}

void EstimatorRun::OnReport(const estimator::FrameReport& r, const estimator::Ekf& filter) {
  const Odometry& o = r.odometry;
  std::optional<Eigen::Vector3d> p_true;
  if (const std::optional<Eigen::Isometry3d> T = TruePoseAt(o.t_ns)) p_true = T->translation();
  double err = NAN, nees = NAN;
  const Eigen::Matrix3d Pp = o.pose_covariance.topLeftCorner<3, 3>();
  if (p_true) {
    err = (o.p_W_B - *p_true).norm();
    nees = PositionNees(o.p_W_B, *p_true, Pp);
    if (std::isfinite(nees)) {
      nees_sum_ += nees;
      ++nees_count_;
    }
  }
  ScoreLandmarks(r, filter);
  if (std::isfinite(err)) latest_error_m_.store(err, std::memory_order_relaxed);
  frame_ms_.push_back(r.update_ms);
  dopt_last_ = r.d_optimality;
  WriteEstimatorCsvRow(csv_.get(), r, err, nees);
}

// Ground truth at t_ns: position linear, attitude slerped between the IMU
// ticks around it.
std::optional<Eigen::Isometry3d> EstimatorRun::TruePoseAt(std::int64_t t_ns) const {
  for (std::size_t k = 1; k < recent_truth_.size(); ++k) {
    const VehicleState& a = recent_truth_[k - 1].truth.state;
    const VehicleState& b = recent_truth_[k].truth.state;
    if (a.t_ns > t_ns || t_ns > b.t_ns) continue;
    const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(std::max<std::int64_t>(1, b.t_ns - a.t_ns));
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = a.q_W_B.slerp(s, b.q_W_B).toRotationMatrix();
    T.translation() = a.p_W_B + s * (b.p_W_B - a.p_W_B);
    return T;
  }
  return std::nullopt;
}

void EstimatorRun::ScoreLandmarks(const estimator::FrameReport& r, const estimator::Ekf& filter) {
  // The report's frame is the pending one of its camera with its stamp;
  // the truth is taken at the frame's true exposure.
  const int c = IndexOf(r.camera);
  for (auto f = pending_depths_.begin(); f != pending_depths_.end(); ++f) {
    if (f->camera != c || f->stamp_ns != r.stamp_ns) continue;
    const std::optional<Eigen::Isometry3d> T_W_B = TruePoseAt(f->exposure_ns);
    if (T_W_B && !f->depth_m.empty()) {
      const Eigen::Isometry3d T_W_C = *T_W_B * T_B_C_[static_cast<std::size_t>(c)];
      for (const LandmarkTruthRow& row :
           landmark_truth_.Observe(r.odometry.t_ns, c, T_W_C, f->depth_m, filter.state(), filter.covariance())) {
        std::fprintf(landmarks_.get(), "%lld,%s,%ld,%.6g,%.6g,%.6g,%.3f,%.3f,%.3f,%.3f\n", static_cast<long long>(row.t_ns),
                     NameOf(r.camera), row.id, row.rho, row.sigma_rho, row.true_rho, row.uv.x(), row.uv.y(),
                     row.uv_true.x(), row.uv_true.y());
        if (std::isfinite(row.uv_true.x())) pixel_errors_[static_cast<std::size_t>(c)].push_back(row.PixelError());
        if (row.rho > 0.0) inverse_depth_errors_.push_back(std::abs(std::log(row.rho / row.true_rho)));
      }
    }
    pending_depths_.erase(f);
    break;
  }
}

EstimatorMetrics EstimatorRun::Finish() {
  const estimator::Ekf& ekf = session_.filter();
  const double cpu_ms = session_.cpu_ms();
  EstimatorMetrics m;
  if (ekf.initialized()) {
    m.final_position_error_m = (ekf.Estimate().p_W_B - last_truth_.p_W_B).norm();
  }
  m.distance_m = distance_m_;
  m.drift_percent = distance_m_ > 0 ? 100.0 * m.final_position_error_m / distance_m_ : 0.0;
  m.ate_rmse_m = AbsoluteTrajectoryError(truth_, estimate_);
  m.nees_position_mean = nees_count_ ? nees_sum_ / nees_count_ : 0.0;
  m.features_inserted_visible = ekf.inserted_total(0);
  m.features_inserted_thermal = ekf.inserted_total(1);
  m.features_inserted = m.features_inserted_visible + m.features_inserted_thermal;
  m.dopt_final = dopt_last_;
  m.track_length_median = Statistics(WriteTracksCsv(folder_ / "tracks.csv", ekf.TrackRecords())).median;
  m.estimator_cpu_fraction = run_s_ > 0 ? 1e-3 * cpu_ms / run_s_ : 0.0;
  m.estimator_cpu_s = 1e-3 * cpu_ms;
  m.estimator_ms_p99 = Quantile(frame_ms_, 0.99);
  m.diverged = ekf.diverged();
  m.resets = ekf.resets();
  const auto& cams = ekf.state().cameras;
  m.time_offset_error_ms_visible = 1e3 * (cams[0].time_offset_s - time_offsets_s_[0]);
  m.time_offset_error_ms_thermal = 1e3 * (cams[1].time_offset_s - time_offsets_s_[1]);
  m.extrinsic_rotation_error_deg_visible = RotationBetweenDeg(cams[0].q_B_C.toRotationMatrix(), T_B_C_[0].rotation());
  m.extrinsic_rotation_error_deg_thermal = RotationBetweenDeg(cams[1].q_B_C.toRotationMatrix(), T_B_C_[1].rotation());
  m.landmark_pixel_error_p50_visible = Quantile(pixel_errors_[0], 0.5);
  m.landmark_pixel_error_p50_thermal = Quantile(pixel_errors_[1], 0.5);
  m.landmark_inverse_depth_error_p50 = Quantile(inverse_depth_errors_, 0.5);
  for (File* f : {&tum_, &csv_, &log_, &landmarks_}) f->reset();
  return m;
}

}  // namespace murk
