// The filter as every host runs it: the simulated flight
// (harness/estimator_run.h), `murk replay` (harness/replay.h) and the
// ROS node (apps/ros/ros_node.cc) push sensor messages into one session and
// read what comes out through sinks.  The session
//   - puts messages back into stamp order when asked (a live host's topics
//     arrive on connections of their own: reorder_window_ns, ReorderBuffer),
//     or passes them on as pushed (a file, or the simulator, which hands an
//     image over late on purpose: ImageDueNs);
//   - feeds them to the Ekf, timing its CPU;
//   - re-initialises the filter in motion after a divergence reset, when
//     asked to (a host without a safety monitor to decide it);
//   - hands every message, estimate, frame report and event to its sinks,
//     in this order per message: OnMessage (before the filter has it), then
//     for an IMU sample OnEstimate (once initialised) and OnImu, then the
//     events and the reports it caused.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "estimator/ekf.h"
#include "estimator/estimator_params.h"
#include "estimator/reorder_buffer.h"
#include "models/messages.h"

namespace murk::estimator {

/// What a host does with the session's output; every call is optional.
class SessionSink {
 public:
  virtual ~SessionSink() = default;
  /// A message about to reach the filter (`filter` as it is before it).
  virtual void OnMessage(const SensorMessage& /*message*/, const Ekf& /*filter*/) {}
  /// The estimate at an IMU sample the filter has taken, once initialised.
  virtual void OnEstimate(const Odometry& /*estimate*/, const Ekf& /*filter*/) {}
  /// An IMU sample the filter has taken (initialised or not).
  virtual void OnImu(const ImuSample& /*sample*/, const Ekf& /*filter*/) {}
  virtual void OnEvent(const FilterEvent& /*event*/) {}
  /// A processed frame (`filter` as the updates of the message that
  /// processed it left it: an IMU sample may process two frames).
  virtual void OnReport(const FrameReport& /*report*/, const Ekf& /*filter*/) {}
};

struct SessionOptions {
  /// Hold messages this long to restore stamp order (live topics); none:
  /// feed them as pushed.
  std::optional<std::int64_t> reorder_window_ns;
  /// After a divergence reset, re-initialise in motion at the next IMU
  /// sample (Ekf::ReinitializeInAir): for hosts without a safety monitor.
  bool reinitialize_after_reset{false};
};

class FilterSession {
 public:
  /// The filter of `params` on the believed calibration, starting at
  /// `start_p_W` with `start_yaw_rad` (the world frame's origin and heading).
  FilterSession(const EstimatorParams& params, const RigCalibration& rig, const ImuNoiseParams& imu,
                const Eigen::Vector3d& start_p_W, double start_yaw_rad, SessionOptions options = {});

  /// Sinks are called in the order added; they must outlive the session.
  void AddSink(SessionSink* sink) { sinks_.push_back(sink); }

  /// A message into the session: fed now, or when the reorder window has
  /// passed it (a message later than one already fed is dropped and counted).
  void Push(SensorMessage message);
  /// Feeds every message the reorder window still holds.
  void Flush();
  /// In-air re-initialisation at t_ns (a safety monitor's request;
  /// Ekf::ReinitializeInAir), if the filter is initialised.
  void Reinitialize(std::int64_t t_ns);

  /// The IMU time from which the filter may take an image of `camera`
  /// stamped `stamp_ns`: its estimated exposure (stamp − t̂_d) plus
  /// Ekf::CoreLagS().  An image pushed before the IMU sample of that time
  /// is processed as if it had been pushed when it arrived, so a host may
  /// form it until then (the simulator's lazy frames).
  std::int64_t ImageDueNs(CameraId camera, std::int64_t stamp_ns) const;

  /// The estimate and the health a safety monitor watches, now.
  EstimateSnapshot Snapshot() const;
  const Ekf& filter() const { return ekf_; }
  /// The filter's CPU time so far (its thread's), ms.
  double cpu_ms() const { return cpu_ms_; }
  /// Messages the reorder window dropped as too late.
  int dropped_late() const { return reorder_ ? reorder_->dropped() : 0; }

 private:
  void Feed(const SensorMessage& message);
  void Dispatch();

  Ekf ekf_;
  SessionOptions options_;
  std::optional<ReorderBuffer> reorder_;
  std::vector<SessionSink*> sinks_;
  double cpu_ms_{0.0};
  int resets_seen_{0};
};

}  // namespace murk::estimator
