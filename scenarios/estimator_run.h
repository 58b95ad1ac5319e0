// The estimator's part of a run: feeds the filter the run's IMU samples and
// images, writes
//   estimate.tum    the estimate at IMU rate (TUM: t x y z qx qy qz qw)
//   estimator.csv   one row per processed image (FrameReport)
//   estimator.log   the filter's events (initialisation, suspensions, resets)
//   landmarks.csv   every landmark at every frame against its true point
//                   (scenarios/landmark_truth.h)
// and scores it against ground truth (scenarios/trajectory_metrics.h).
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
#include "scenarios/estimate_feed.h"
#include "scenarios/estimator_files.h"
#include "scenarios/flight_loop.h"
#include "scenarios/landmark_truth.h"
#include "scenarios/scenario.h"
#include "scenarios/trajectory_metrics.h"

namespace murk {

struct EstimatorMetrics {
  double final_position_error_m{0.0};
  double distance_m{0.0};              // length of the true path while the filter ran
  double drift_percent{0.0};           // 100 · final error / distance
  double ate_rmse_m{0.0};              // AbsoluteTrajectoryError of estimate.tum
  double nees_position_mean{0.0};
  int features_inserted{0};
  int features_inserted_visible{0};
  int features_inserted_thermal{0};
  double dopt_final{0.0};
  // Track length: the frames a landmark was measured on (good updates),
  // median over every landmark of the run (tracks.csv lists them; an even
  // count's median is the mean of the middle two, as numpy's).
  double track_length_median{0.0};
  double estimator_cpu_fraction{0.0};  // estimator CPU s per simulated s
  double estimator_cpu_s{0.0};         // its CPU time over the run
  double estimator_ms_p99{0.0};        // per processed image
  bool diverged{false};
  int resets{0};
  // The final calibration estimate against the simulator's truth: time
  // offset (estimated − configured, ms: a bolometer's lag delays the
  // thermal image beyond it) and the rotation between the estimated and
  // the true R_B_C (deg), per camera.
  double time_offset_error_ms_visible{0.0};
  double time_offset_error_ms_thermal{0.0};
  double extrinsic_rotation_error_deg_visible{0.0};
  double extrinsic_rotation_error_deg_thermal{0.0};
  // Against the true points (landmark_truth.h), medians over all rows.
  double landmark_pixel_error_p50_visible{0.0};
  double landmark_pixel_error_p50_thermal{0.0};
  double landmark_inverse_depth_error_p50{0.0};  // |ln(ρ̂/ρ)|

  /// The keys above, as metrics.json holds them.
  nlohmann::ordered_json ToJson() const;
};

/// The flight's host of the filter session: it hands the session the
/// simulator's samples and frames (a frame when the filter is about to need
/// it) and is the session's sink for the run files and the truth scores.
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
  // The session's sink.
  void OnEstimate(const Odometry& estimate, const estimator::Ekf& filter) override;
  void OnEvent(const estimator::FilterEvent& event) override;
  void OnReport(const estimator::FrameReport& report, const estimator::Ekf& filter) override;
  void ScoreLandmarks(const estimator::FrameReport& report, const estimator::Ekf& filter);
  /// The true body pose at t_ns, between the IMU ticks around it.
  std::optional<Eigen::Isometry3d> TruePoseAt(std::int64_t t_ns) const;

  estimator::FilterSession session_;
  File tum_;
  File csv_;
  File log_;
  std::deque<GroundTruthRow> recent_truth_;  // to pair reports with truth
  std::optional<Eigen::Vector3d> last_true_p_;
  Trajectory truth_, estimate_;  // as groundtruth.tum and estimate.tum hold them
  std::vector<double> frame_ms_;
  double nees_sum_{0.0};
  int nees_count_{0};
  std::optional<std::int64_t> first_estimate_ns_;
  double run_s_{0.0};  // simulated time the filter has run
  double distance_m_{0.0};
  double dopt_last_{0.0};
  VehicleState last_truth_;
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
