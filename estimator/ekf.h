// The visual–thermal–inertial filter (the paper's Section III; ROVIO's
// iterated EKF with photometric patch updates, ROVTIO's per-camera
// handling).  docs/estimator.md gives the state, equations and parameters.
//
// Inputs in time order on the IMU clock: IMU samples and camera images of
// either camera, asynchronously; an image may arrive after IMU samples
// later than its exposure.  The filter core (mean and covariance) lags:
// it advances only to (latest IMU time − CoreLagS()), through the
// buffered IMU samples, and processes each queued image when it passes the
// image's exposure time (stamp − the camera's time offset), in that order.
// The lag follows the estimated time offsets (CoreLagS), so an image that
// arrives within `max_image_delay_s` of its stamp is used however late its
// camera stamps; an image whose exposure the core has already passed (it
// arrived later than that, or the lag is at `max_core_lag_s`) is skipped
// and counted.
// Estimate() is the core's mean propagated (mean only) through the buffered
// samples to the latest one: odometry at IMU rate, with the core's
// covariance.  Per image of camera c:
//   1. a frozen frame (flagged, or identical to the last) suspends c's updates;
//   2. each of c's landmarks: iterated EKF on its QR-reduced photometric
//      error (estimator/patch.h), Mahalanobis gate, patch rejection;
//   3. landmarks that left the image, failed too often or got an impossible
//      depth are removed;
//   4. the standstill detector takes the updated landmarks' pixels and the
//      IMU samples since the last frame; while the vehicle is stationary,
//      the zero-velocity update (estimator/zero_velocity.h);
//   5. free slots are filled from the entropy-mask corner candidates, best
//      across both cameras (the other camera's from its last frame);
//   6. a camera silent for longer than max_inactive_s loses its landmarks;
//   7. divergence checks (non-finite state, speed, position covariance) reset
//      the filter, which keeps its pose and goes on.
// The parts, each in its own file: estimator/state_helper.h (every
// covariance operation), estimator/initialization.h (the static start),
// estimator/photometric_update.h (the per-landmark IEKF),
// estimator/feature_manager.h (insertion, removal, tracks) and
// estimator/health_monitor.h (the divergence checks).  Ekf buffers and
// queues the inputs and orchestrates.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "estimator/ekf_params.h"
#include "estimator/ekf_state.h"
#include "estimator/entropy_mask.h"
#include "estimator/feature_candidates.h"
#include "estimator/feature_manager.h"
#include "estimator/health_monitor.h"
#include "estimator/initialization.h"
#include "estimator/patch.h"
#include "estimator/photometric_update.h"
#include "estimator/propagation.h"
#include "estimator/zero_velocity.h"
#include "models/camera_calibration.h"
#include "models/messages.h"

namespace murk::estimator {

/// What one processed image did (a row of estimator.csv).
struct FrameReport {
  Odometry odometry;          // after the update
  CameraId camera{CameraId::kVisible};
  std::int64_t stamp_ns{0};   // the image's stamp
  bool suspended{false};      // frozen frame: no update
  std::array<int, kCameras> tracked{};   // landmarks updated by this frame (its camera only)
  std::array<int, kCameras> active{};    // landmarks in the state, per owner camera
  std::array<int, kCameras> inserted{};  // inserted at this frame
  int rejected{0};            // updates refused by the gate or the patch check
  double pixel_motion_px{0.0};  // median landmark motion since the camera's last frame (zero_velocity.h)
  bool zero_velocity{false};  // the zero-velocity update was applied
  double d_optimality{0.0};   // det(Σ_pose)^(1/6), the paper's Eq. 4
  double update_ms{0.0};      // CPU time of this frame's processing
  double time_offset_s{0.0};        // its camera's t̂_d after the update ...
  double time_offset_sigma_s{0.0};  // ... and its σ
  std::vector<LandmarkPixel> landmarks;  // the landmarks this frame updated, at their pixel after it
};

/// A divergence reset (HealthMonitor): when, and why.
struct ResetEvent {
  std::int64_t t_ns{0};
  std::string cause;
};

/// A logged event (initialisation, a camera suspended or dropped, a reset).
struct FilterEvent {
  std::int64_t t_ns;
  std::string text;
};

class Ekf {
 public:
  /// `rig` gives the cameras' intrinsics, extrinsics and time offsets,
  /// `imu` the process noise.  `start_p_W`, `start_yaw` define the world
  /// frame (the take-off pose).
  Ekf(const EkfParams& params, const RigCalibration& rig, const ImuNoiseParams& imu,
      const EntropyMaskConfig& mask, const CornerParams& corners, const Eigen::Vector3d& start_p_W,
      double start_yaw_rad);

  /// Buffers the sample (samples not later than the last are ignored) and
  /// advances the core to (its time − CoreLagS()), processing the images
  /// it passes.
  void AddImu(const ImuSample& sample);
  /// Queues an image, processed when the core reaches its exposure time;
  /// skipped (and logged) if the core is already past it.
  void AddImage(const Image& image);
  /// How far the core lags the latest IMU sample:
  ///   L = min(max_core_lag_s, max_image_delay_s + max(0, max_c (t̂_d,c + 3·σ_td,c)))
  /// over the enabled cameras c.  An image stamped s reaches the filter at
  /// IMU time s + (its delivery delay ≤ max_image_delay_s) and is due at its
  /// exposure s − t_d: with t_d within 3σ of t̂_d the core has not passed
  /// it, whatever the offset (a camera stamping 45 ms late needs L ≥ 45 ms).
  double CoreLagS() const;
  /// Images skipped because the core had passed their exposure.
  int skipped_late() const { return skipped_late_; }
  bool initialized() const { return initialized_; }
  /// The estimate at the latest IMU sample (valid once initialized): the
  /// core's mean propagated through the buffered samples, the core's
  /// covariance, ω_B = ω_m − b̂_g of the latest sample.
  Odometry Estimate() const;
  /// The core's time (≤ the latest IMU sample's by up to CoreLagS() and
  /// one IMU interval); state() and covariance() are the core's.
  std::int64_t core_t_ns() const { return t_ns_; }
  /// Reports and events since the last call.
  std::vector<FrameReport> TakeReports();
  std::vector<FilterEvent> TakeEvents();

  int inserted_total(int camera) const { return features_.inserted_total(camera); }
  /// Every landmark's track length so far (FeatureManager::TrackRecords).
  std::vector<TrackRecord> TrackRecords() const { return features_.TrackRecords(x_); }
  /// The entropy mask of camera c's latest processed frame (FeatureManager::MaskImage).
  cv::Mat MaskImage(CameraId camera) const { return features_.MaskImage(IndexOf(camera)); }
  int resets() const { return resets_; }
  const std::vector<ResetEvent>& reset_events() const { return reset_events_; }
  /// The IMU noise the filter uses: the calibration's until the static
  /// start, then as CheckImuNoise left it against the rest's (rest_noise()).
  const ImuNoiseParams& imu_noise() const { return imu_; }
  const RestNoise& rest_noise() const { return rest_noise_; }
  int reinitializations() const { return reinitializations_; }

  /// In-air re-initialisation (a safety monitor's call, logged at t): the
  /// pose (p, q) and the velocity are kept and their covariance inflated
  /// (InflateForReinitialization: σ_p reinit_position_sigma_m, σ_v
  /// reinit_velocity_sigma_m_s, yaw σ reinit_yaw_sigma_rad, the tilt's
  /// kept); the biases, extrinsics and time offsets keep their estimates and
  /// covariance (learnt in flight, and not what a lost track corrupts);
  /// every landmark is dropped (the next frames re-seed them) and the
  /// health monitor's and cameras' clocks restart.
  void ReinitializeInAir(std::int64_t t_ns);

  /// For a safety monitor: the landmarks updated by the latest processed
  /// frame of each enabled camera, summed over the cameras; a camera whose
  /// last usable frame is older than its max_inactive_s (a dropout, a
  /// freeze) counts none.
  int tracked_last() const;
  /// √ of the largest diagonal entry of the core's position covariance, m.
  double position_sigma_m() const;
  bool diverged() const { return diverged_; }
  const FilterState& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return P_; }

 private:
  struct CameraRuntime {
    bool enabled{false};
    CameraModel model{CameraIntrinsics{}};
    EkfCameraParams params;
    std::vector<std::uint8_t> last_data;
    std::int64_t last_active_ns{0};
    bool suspended{false};
    bool dropped{false};
    int tracked_last{0};  // landmarks its latest processed frame updated
  };

  /// The image's estimated exposure time on the IMU clock: stamp − t̂_d.
  std::int64_t ExposureNs(const Image& image) const;
  void Initialize(std::int64_t t_ns);
  /// Moves the core through the buffered samples not later than t.
  void AdvanceCore(std::int64_t t_ns);
  /// The queued image with the earliest exposure time (the first of equals).
  std::deque<Image>::iterator NextImage();
  void PropagateTo(std::int64_t t_ns, const ImuSample& sample);
  /// Brings the output (Estimate) to the latest sample: from the core if
  /// the core changed other than by a whole buffered interval, else only
  /// through the samples it has not yet been propagated through.
  void UpdateOutput();
  /// The core's mean and covariance as odometry at its time.
  Odometry CoreOdometry() const;
  void ProcessImage(const Image& image);
  /// The bias-corrected rates of every interval of the history and the
  /// buffer, relative to the core's time (RateHistory).
  RateHistory RatesAroundCore() const;
  void DropCamera(int camera, std::int64_t t_ns, const std::string& why);
  /// Step 4 above: feeds the detector, applies the update while
  /// stationary, logs when it engages and disengages; clears the IMU
  /// windows of the update and of the camera.
  void DetectStandstill(int camera, std::vector<LandmarkPixel> pixels, FrameReport* report);
  /// The health monitor's checks; a divergence resets the filter.
  void CheckHealth(std::int64_t t_ns, int inserted);
  void Log(std::int64_t t_ns, const std::string& text);

  EkfParams params_;
  ImuNoiseParams imu_;
  RestNoise rest_noise_;
  ProcessNoise noise_;
  std::array<CameraRuntime, kCameras> cams_;
  Eigen::Vector3d start_p_W_;
  double start_yaw_;
  FeatureManager features_;
  HealthMonitor health_;
  ZeroVelocityDetector standstill_;
  bool has_moved_{false};  // a frame showed motion since initialisation (until_first_motion)
  ImuWindow imu_window_;  // the samples the core went through since the last frame (the update's)
  std::array<ImuWindow, kCameras> camera_windows_;  // ... since each camera's last frame (the detector's)
  bool stationary_{false};

  bool initialized_{false};
  std::vector<ImuSample> init_samples_;
  std::int64_t t_ns_{0};               // the core's time
  std::optional<ImuSample> last_sample_;  // the last sample the core went through
  ImuSample held_;                        // the core's last interval's mean sample (the rate at a frame)
  std::deque<ImuSample> imu_buffer_;      // the samples after it, in time order
  std::deque<ImuSample> imu_history_;     // the samples the core went through, the last max_core_lag_s
  FilterState output_;                    // the robot part of the core, propagated ...
  std::size_t output_steps_{0};           // ... through this many of imu_buffer_
  bool output_stale_{true};               // the core changed: output_ restarts from it
  FilterState x_;
  FilterState last_good_;  // after the last frame with a finite state
  Eigen::MatrixXd P_;
  Transition transition_;  // of the last IMU step, kept so that its storage is reused
  Eigen::MatrixXd F_P_;    // PropagateCovariance's workspace
  std::deque<Image> queue_;  // time order of exposure (at insertion)
  std::vector<FrameReport> reports_;
  std::vector<FilterEvent> events_;
  int resets_{0};
  std::vector<ResetEvent> reset_events_;
  int skipped_late_{0};
  int reinitializations_{0};
  bool diverged_{false};
};

/// det(Σ)^(1/n) of an n×n covariance (the D-optimality criterion).
double DOptimality(const Eigen::MatrixXd& covariance);

}  // namespace murk::estimator
