#include "harness/estimator_run.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/geometry.h"
#include "harness/estimator_files.h"
#include "harness/trajectory_metrics.h"
#include "models/quantile.h"

namespace murk {
namespace {

constexpr std::size_t kMaxPendingFrames = 16;

}  // namespace

EstimatorRun::EstimatorRun(const Scenario& scenario, const VehicleState& start, const std::filesystem::path& folder)
    : session_(scenario.params.estimator, scenario.BelievedRig(), scenario.BelievedImu(), start.p_W_B,
               YawOf(start.q_W_B)),
      score_([this](std::int64_t t_ns) { return TruthAt(t_ns); }, 0),
      files_(folder, score_),
      believed_imu_(scenario.BelievedImu()),
      T_B_C_{scenario.params.sensors.visible.mount.T_B_C(), scenario.params.sensors.thermal.mount.T_B_C()},
      time_offsets_s_{scenario.params.sensors.visible.mount.time_offset_s,
                      scenario.params.sensors.thermal.mount.time_offset_s},
      landmark_truth_({CameraModel(scenario.params.sensors.visible.intrinsics),
                       CameraModel(scenario.params.sensors.thermal.intrinsics)}),
      folder_(folder) {
  landmarks_ = OpenForWriting(folder / "landmarks.csv");
  std::fputs("#timestamp [ns],camera,id,rho [m^-1],sigma_rho [m^-1],true_rho [m^-1],u [px],v [px],u_true [px],v_true [px]\n",
             landmarks_.get());
  session_.AddSink(&score_);
  session_.AddSink(&files_);
  session_.AddSink(this);
}

EstimatorRun::~EstimatorRun() = default;

std::vector<sim::CameraFrame> EstimatorRun::OnStep(StepEvents& ev) {
  for (const controller::SafetyEvent& e : ev.safety)
    std::fprintf(files_.log(), "%.6f safety monitor: %s -> %s: %s; %s\n", ToSeconds(e.t_ns), controller::ToString(e.from),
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
    recent_truth_.push_back(*ev.groundtruth);
    score_.AddTruth(ev.groundtruth->truth.state);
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
  return formed;
}

std::vector<sim::CameraFrame> EstimatorRun::Drain() {
  std::vector<sim::CameraFrame> formed;
  for (sim::PendingFrame& p : waiting_) formed.push_back(p.frame.get());
  waiting_.clear();
  return formed;
}

void EstimatorRun::OnReport(const estimator::FrameReport& r, const estimator::Ekf& filter) {
  ScoreLandmarks(r, filter);
  if (std::isfinite(score_.latest_error_m())) latest_error_m_.store(score_.latest_error_m(), std::memory_order_relaxed);
}

// Ground truth at t_ns, between the IMU ticks around it.
std::optional<drivers::GroundTruthSample> EstimatorRun::TruthAt(std::int64_t t_ns) const {
  for (std::size_t k = 1; k < recent_truth_.size(); ++k) {
    const GroundTruthRow& a = recent_truth_[k - 1];
    const GroundTruthRow& b = recent_truth_[k];
    if (a.truth.state.t_ns > t_ns || t_ns > b.truth.state.t_ns) continue;
    return TruthBetween(a.Sample(), b.Sample(), t_ns);
  }
  return std::nullopt;
}

void EstimatorRun::ScoreLandmarks(const estimator::FrameReport& r, const estimator::Ekf& filter) {
  // The report's frame is the pending one of its camera with its stamp;
  // the truth is taken at the frame's true exposure.
  const int c = IndexOf(r.camera);
  for (auto f = pending_depths_.begin(); f != pending_depths_.end(); ++f) {
    if (f->camera != c || f->stamp_ns != r.stamp_ns) continue;
    const std::optional<drivers::GroundTruthSample> g = TruthAt(f->exposure_ns);
    if (g && !f->depth_m.empty()) {
      Eigen::Isometry3d T_W_B = Eigen::Isometry3d::Identity();
      T_W_B.linear() = g->state.q_W_B.toRotationMatrix();
      T_W_B.translation() = g->state.p_W_B;
      const Eigen::Isometry3d T_W_C = T_W_B * T_B_C_[static_cast<std::size_t>(c)];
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
  const std::vector<double> tracks = WriteTracksCsv(folder_ / "tracks.csv", session_.filter().TrackRecords());
  EstimatorMetrics m = score_.Finish(session_, believed_imu_, tracks);
  // Against the simulator's own calibration and points.
  const auto& cams = session_.filter().state().cameras;
  for (std::size_t c = 0; c < estimator::kCameras; ++c) {
    m.time_offset_error_ms[c] = 1e3 * (cams[c].time_offset_s - time_offsets_s_[c]);
    m.extrinsic_rotation_error_deg[c] = RotationBetweenDeg(cams[c].q_B_C.toRotationMatrix(), T_B_C_[c].rotation());
    if (!pixel_errors_[c].empty()) m.landmark_pixel_error_p50[c] = Quantile(pixel_errors_[c], 0.5);
  }
  if (!inverse_depth_errors_.empty()) m.landmark_inverse_depth_error_p50 = Quantile(inverse_depth_errors_, 0.5);
  files_.Close();
  landmarks_.reset();
  return m;
}

}  // namespace murk
