// The estimator's part of a run: feeds the filter the run's IMU samples and
// images, writes
//   estimate.tum    the estimate at IMU rate (TUM: t x y z qx qy qz qw)
//   estimator.csv   one row per processed image (FrameReport)
//   estimator.log   the filter's events (initialisation, suspensions, resets)
//   landmarks.csv   every landmark at every frame against its true point
//                   (harness/landmark_truth.h)
// and scores it against ground truth (harness/estimator_score.h).
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "estimator/filter_session.h"
#include "harness/estimate_feed.h"
#include "harness/estimator_files.h"
#include "harness/estimator_score.h"
#include "harness/flight_loop.h"
#include "harness/landmark_truth.h"
#include "harness/scenario.h"
#include "harness/trajectory_metrics.h"

namespace murk {

/// The flight's host of the filter session: it hands the session the
/// simulator's samples and frames (a frame when the filter is about to need
/// it).  The session's sinks: the score, the run files, and this, for the
/// landmarks against their true points.
class EstimatorRun : private estimator::SessionSink {
 public:
  /// Starts the filter with the take-off pose `start` (the world frame).
  EstimatorRun(const Scenario& scenario, const VehicleState& start, const std::filesystem::path& folder);
  ~EstimatorRun();

  /// One physics step's IMU sample (with its ground truth) and the frames
  /// delivered at it (`events.forming`, taken), after the safety monitor's
  /// request to re-initialise, if any.  A frame is awaited and given to the
  /// filter only when the filter is about to need it (its lane may still be
  /// forming it meanwhile); returns the frames awaited at this step, for
  /// the run's media.
  std::vector<sim::CameraFrame> OnStep(StepEvents& events);
  /// The frames still waiting for the filter, awaited (at the run's end).
  std::vector<sim::CameraFrame> Drain();
  /// The filter now, for the controller and the safety monitor.
  EstimateSnapshot Snapshot() const { return session_.Snapshot(); }
  /// The position error of the latest processed frame against the truth, m
  /// (NaN before the first); safe to read from another thread.
  double latest_error_m() const { return latest_error_m_.load(std::memory_order_relaxed); }
  /// The entropy mask of the camera's latest processed frame (empty before it).
  cv::Mat MaskImage(CameraId camera) const { return session_.filter().MaskImage(camera); }
  EstimatorMetrics Finish();

 private:
  // The session's sink, after the score and the files.
  void OnReport(const estimator::FrameReport& report, const estimator::Ekf& filter) override;
  void ScoreLandmarks(const estimator::FrameReport& report, const estimator::Ekf& filter);
  /// The truth at t_ns, between the IMU ticks around it.
  std::optional<drivers::GroundTruthSample> TruthAt(std::int64_t t_ns) const;

  estimator::FilterSession session_;
  std::deque<GroundTruthRow> recent_truth_;  // to pair reports with truth
  EstimatorScore score_;
  EstimatorFiles files_;
  ImuNoiseParams believed_imu_;
  // The rendered depth of frames given to the filter and not yet scored
  // (it queues them), by camera and exposure time.
  struct PendingDepth {
    int camera;
    std::int64_t stamp_ns;     // the image's
    std::int64_t exposure_ns;  // the truth's
    cv::Mat depth_m;
  };
  std::deque<PendingDepth> pending_depths_;
  std::array<Eigen::Isometry3d, estimator::kCameras> T_B_C_;
  std::array<double, estimator::kCameras> time_offsets_s_;  // the true ones
  std::atomic<double> latest_error_m_{std::nan("")};
  std::int64_t last_imu_ns_{0};
  std::deque<sim::PendingFrame> waiting_;  // delivered, not yet due to the filter
  LandmarkTruth landmark_truth_;
  File landmarks_;
  std::array<std::vector<double>, estimator::kCameras> pixel_errors_;
  std::vector<double> inverse_depth_errors_;
  std::filesystem::path folder_;  // the run's, for tracks.csv at the end
};

}  // namespace murk
