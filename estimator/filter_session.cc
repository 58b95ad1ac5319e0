#include "estimator/filter_session.h"

#include <utility>

#include "models/cpu_clock.h"

namespace murk::estimator {

FilterSession::FilterSession(const EstimatorParams& params, const RigCalibration& rig, const ImuNoiseParams& imu,
                             const Eigen::Vector3d& start_p_W, double start_yaw_rad, SessionOptions options)
    : ekf_(params.ekf, rig, imu, params.entropy_mask, params.corners, start_p_W, start_yaw_rad), options_(options) {
  if (options_.reorder_window_ns) reorder_.emplace(*options_.reorder_window_ns);
}

void FilterSession::Push(SensorMessage message) {
  if (!reorder_) {
    Feed(message);
    return;
  }
  reorder_->Push(std::move(message));
  while (std::optional<SensorMessage> m = reorder_->Pop()) Feed(*m);
}

void FilterSession::Flush() {
  if (!reorder_) return;
  while (std::optional<SensorMessage> m = reorder_->Pop(/*flush=*/true)) Feed(*m);
}

void FilterSession::Reinitialize(std::int64_t t_ns) {
  if (!ekf_.initialized()) return;
  const double cpu0 = ThreadCpuMs();
  ekf_.ReinitializeInAir(t_ns);
  cpu_ms_ += ThreadCpuMs() - cpu0;
  Dispatch();
}

EstimateSnapshot FilterSession::Snapshot() const {
  EstimateSnapshot s;
  s.initialized = ekf_.initialized();
  if (!s.initialized) return s;
  s.odometry = ekf_.Estimate();
  s.tracked_landmarks = ekf_.tracked_last();
  s.position_sigma_m = ekf_.position_sigma_m();
  s.resets = ekf_.resets();
  return s;
}

std::int64_t FilterSession::ImageDueNs(CameraId camera, std::int64_t stamp_ns) const {
  return stamp_ns - ToNanoseconds(ekf_.state().cameras[static_cast<std::size_t>(IndexOf(camera))].time_offset_s) +
         ToNanoseconds(ekf_.CoreLagS());
}

void FilterSession::Feed(const SensorMessage& message) {
  for (SessionSink* s : sinks_) s->OnMessage(message, ekf_);
  const double cpu0 = ThreadCpuMs();
  if (const ImuSample* sample = std::get_if<ImuSample>(&message)) {
    if (options_.reinitialize_after_reset && ekf_.resets() > resets_seen_) {
      resets_seen_ = ekf_.resets();
      ekf_.ReinitializeInAir(sample->t_ns);
    }
    ekf_.AddImu(*sample);
    cpu_ms_ += ThreadCpuMs() - cpu0;
    if (ekf_.initialized()) {
      const Odometry estimate = ekf_.Estimate();
      for (SessionSink* s : sinks_) s->OnEstimate(estimate, ekf_);
    }
    for (SessionSink* s : sinks_) s->OnImu(*sample, ekf_);
  } else {
    ekf_.AddImage(std::get<Image>(message));
    cpu_ms_ += ThreadCpuMs() - cpu0;
  }
  Dispatch();
}

void FilterSession::Dispatch() {
  for (const FilterEvent& e : ekf_.TakeEvents())
    for (SessionSink* s : sinks_) s->OnEvent(e);
  for (const FrameReport& r : ekf_.TakeReports())
    for (SessionSink* s : sinks_) s->OnReport(r, ekf_);
}

}  // namespace murk::estimator
