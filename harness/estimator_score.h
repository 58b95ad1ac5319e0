// What metrics.json says of the filter, for a simulated flight
// (harness/estimator_run.h) and a replay (harness/replay.h) alike: one
// scorer on the filter session, one struct, the same keys, meanings and
// null rules.
//
// Against the truth (null without it, or when the filter never initialised):
//   final_position_error_m  |p̂ − p| at the last estimate
//   max_position_error_m    the largest |p̂ − p| over the IMU-rate estimates
//   ate_rmse_m              of the IMU-rate estimate, posyaw-aligned
//                           (harness/trajectory_metrics.h)
//   distance_m              the true path's length while the filter ran
//   drift_percent           100 · final error / distance (null under 1 m)
//   nees_position_mean      the frames' position NEES, averaged (null when
//                           none was defined: PositionNees)
//   gravity_error_deg       the angle between the initialised and the true
//                           gravity direction in B, at the first estimate
//   gyro_bias_error_rad_s   |b̂_g − b_g| at the end (null when the truth has
//                           no biases, as a bag's)
// The filter's own:
//   frames_visible, frames_thermal  images pushed to it
//   frames_skipped_late, features_inserted(_visible, _thermal), diverged,
//   resets, reset_events [{t: s since the start, cause}], reinitializations
//   dopt_final              the last frame's D-optimality (null: no frame)
//   track_length_median     frames per landmark track (null: no track)
//   estimator_cpu_s, estimator_cpu_fraction (CPU s per s of data the filter
//   ran), estimator_ms_per_frame_mean, estimator_ms_p99 (per processed
//   frame; null without one)
//   time_offset_ms_<camera>, time_offset_sigma_ms_<camera>  the online
//                           offset at the end and its σ (null for a camera
//                           that sent no frame)
//   path                    the estimate's extent, length and start-to-end
//   imu_noise_calibration, imu_noise_at_rest, imu_noise_used
// Against the simulator's own calibration and points (flights; null in a
// replay): time_offset_error_ms_<camera> (estimated − configured: a
// bolometer's lag delays the thermal image beyond it),
// extrinsic_rotation_error_deg_<camera> (estimated against true R_B_C),
// landmark_pixel_error_p50_<camera>, landmark_inverse_depth_error_p50
// (|ln(ρ̂/ρ)|; harness/landmark_truth.h).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "drivers/sensor_source.h"
#include "estimator/filter_session.h"
#include "models/geometry.h"
#include "harness/trajectory_metrics.h"

namespace murk {

struct EstimatorMetrics {
  using Number = std::optional<double>;  // null in metrics.json when unset
  using PerCamera = std::array<Number, kCameraCount>;

  Number final_position_error_m, max_position_error_m, ate_rmse_m, distance_m, drift_percent, nees_position_mean,
      gravity_error_deg, gyro_bias_error_rad_s;
  std::array<int, kCameraCount> frames{};
  int frames_skipped_late{0};
  std::array<int, kCameraCount> features_inserted_by_camera{};
  int features_inserted{0};
  Number dopt_final, track_length_median;
  double estimator_cpu_s{0.0};
  double estimator_cpu_fraction{0.0};
  Number estimator_ms_per_frame_mean, estimator_ms_p99;
  bool diverged{false};
  int resets{0};
  std::vector<std::pair<double, std::string>> reset_events;  // (s since the start, cause)
  int reinitializations{0};
  PerCamera time_offset_ms, time_offset_sigma_ms;
  nlohmann::ordered_json path, imu_noise_calibration, imu_noise_at_rest, imu_noise_used;
  // Flights only.
  PerCamera time_offset_error_ms, extrinsic_rotation_error_deg, landmark_pixel_error_p50;
  Number landmark_inverse_depth_error_p50;

  /// The keys above, as metrics.json holds them.
  nlohmann::ordered_json ToJson() const;
};

/// The truth at t_ns between samples a and b (a.t ≤ t ≤ b.t): position and
/// biases linear, attitude slerped; the rest a's.
drivers::GroundTruthSample TruthBetween(const drivers::GroundTruthSample& a, const drivers::GroundTruthSample& b,
                                        std::int64_t t_ns);

/// The scorer: a session sink that keeps the estimate and compares it with
/// the truth the host gives.  Add it before the sinks that read its
/// latest_*().
class EstimatorScore : public estimator::SessionSink {
 public:
  /// The truth at a time (interpolated), if it covers that time.
  using TruthLookup = std::function<std::optional<drivers::GroundTruthSample>(std::int64_t t_ns)>;

  /// `truth_at` may be empty (no truth); `t0_ns` is the run's start, from
  /// which reset_events count.
  EstimatorScore(TruthLookup truth_at, std::int64_t t0_ns) : truth_at_(std::move(truth_at)), t0_ns_(t0_ns) {}

  /// The true path, in time order (for the ATE and the distance).
  void AddTruth(const VehicleState& s) {
    truth_.push_back({ToSeconds(s.t_ns), s.p_W_B, s.q_W_B});
    truth_ns_.push_back(s.t_ns);
  }

  void OnMessage(const SensorMessage& message, const estimator::Ekf& filter) override;
  void OnEstimate(const Odometry& estimate, const estimator::Ekf& filter) override;
  void OnReport(const estimator::FrameReport& report, const estimator::Ekf& filter) override;

  /// The latest report's position error and NEES against the truth (NaN
  /// without it).
  double latest_error_m() const { return latest_error_m_; }
  double latest_nees() const { return latest_nees_; }
  const Trajectory& estimate() const { return estimate_; }
  const Trajectory& truth() const { return truth_; }

  /// The metrics at the end: `believed_imu` is the IMU calibration the
  /// filter was given, `track_lengths` tracks.csv's.
  EstimatorMetrics Finish(const estimator::FilterSession& session, const ImuNoiseParams& believed_imu,
                          const std::vector<double>& track_lengths) const;

 private:
  TruthLookup truth_at_;
  std::int64_t t0_ns_;
  Trajectory estimate_, truth_;
  std::vector<std::int64_t> truth_ns_;              // truth_'s stamps
  std::int64_t first_estimate_ns_{0}, last_estimate_ns_{0};
  std::array<int, kCameraCount> frames_{};
  std::vector<double> update_ms_;
  double max_error_m_{0.0};
  bool scored_estimate_{false};
  EstimatorMetrics::Number gravity_error_deg_, dopt_last_;
  double nees_sum_{0.0};
  int nees_count_{0};
  double latest_error_m_{NAN}, latest_nees_{NAN};
};

}  // namespace murk
