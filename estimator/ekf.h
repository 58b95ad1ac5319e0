// The visual–thermal–inertial filter (the paper's Section III; ROVIO's
// iterated EKF with photometric patch updates, ROVTIO's per-camera
// handling).  docs/estimator.md gives the state, equations and parameters.
//
// Inputs in time order on the IMU clock: IMU samples and camera images of
// either camera, asynchronously.  An image is queued and processed as soon
// as the IMU has reached its exposure time (stamp − time offset); the filter
// never waits for a camera.  Per image of camera c:
//   1. a frozen frame (flagged, or identical to the last) suspends c's updates;
//   2. each of c's landmarks: iterated EKF on its QR-reduced photometric
//      error (estimator/patch.h), Mahalanobis gate, patch rejection;
//   3. landmarks that left the image, failed too often or got an impossible
//      depth are removed;
//   4. free slots are filled from the entropy-mask corner candidates, best
//      across both cameras (the other camera's from its last frame);
//   5. a camera silent for longer than max_inactive_s loses its landmarks;
//   6. divergence checks (non-finite state, speed, position covariance) reset
//      the filter, which keeps its pose and goes on.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "estimator/ekf_state.h"
#include "estimator/entropy_mask.h"
#include "estimator/feature_candidates.h"
#include "estimator/patch.h"
#include "estimator/propagation.h"
#include "models/camera_calibration.h"
#include "models/messages.h"
#include "models/params.h"

namespace murk::estimator {

/// Per-camera update parameters, in that camera's intensity units.
struct EkfCameraParams {
  double intensity_sigma{20.0};       // σ of one patch sample (ROVIO: 20 gray levels)
  double huber_k{30.0};               // Huber threshold on a sample's residual
  double max_mean_abs_residual{30.0}; // patch rejection after the fit ...
  double max_relative_residual{0.1};  // ... or this share of the patch's contrast, if larger: a
                                      // patch across a 1000-count hot edge misses by more than a
                                      // few counts of interpolation even when it fits
  double max_gain_change{2.0};        // the fitted gain α must lie in [1/this, this]: α → 0
                                      // "fits" any content as a flat patch
  double min_feature_distance_px{24.0};
  double max_inactive_s{0.5};         // no usable frame for this long: drop the camera's landmarks
  bool estimate_extrinsics{true};

  template <class V>
  void Visit(V& v) {
    v("intensity_sigma", intensity_sigma, Positive());
    v("huber_k", huber_k, Positive());
    v("max_mean_abs_residual", max_mean_abs_residual, Positive());
    v("max_relative_residual", max_relative_residual, NonNegative());
    v("max_gain_change", max_gain_change, InRange(1.0, 1000.0));
    v("min_feature_distance_px", min_feature_distance_px, NonNegative());
    v("max_inactive_s", max_inactive_s, Positive());
    v("estimate_extrinsics", estimate_extrinsics);
  }
};

struct EkfParams {
  bool enabled{true};
  int max_landmarks{25};
  int max_landmarks_per_camera{20};   // no camera holds the whole pool: one that returns gets slots
  PatchParams patch;
  int max_iterations{10};
  double iteration_tolerance_px{0.01};
  double mahalanobis_gate{9.21};       // χ²(2) at 99 %
  int max_failures{3};                 // consecutive failed updates before removal
  double detect_free_fraction{0.0};    // detect corners when this share of slots is free (ROVIO: 0.2)
  double initial_inverse_depth{0.3};   // 1/m, when the camera has no landmark yet
  double initial_inverse_depth_sigma{0.5};
  double initial_bearing_sigma_px{1.0};
  double min_inverse_depth{0.0};       // remove landmarks outside [min, max]
  double max_inverse_depth{10.0};
  double init_duration_s{1.0};         // static initialisation on the ground
  double initial_velocity_sigma{0.05};
  double initial_tilt_sigma{0.01};     // rad
  double initial_yaw_sigma{0.001};     // rad (the world frame is the take-off frame)
  double initial_accel_bias_sigma{0.02};
  double initial_gyro_bias_sigma{0.002};
  double extrinsic_rotation_sigma{0.005};     // prior σ of the calibration
  double extrinsic_translation_sigma{0.005};
  double extrinsic_rotation_walk{1e-4};       // rad/√s
  double extrinsic_translation_walk{1e-4};    // m/√s
  double bearing_walk{1e-3};                  // rad/√s
  double inverse_depth_walk{1e-3};            // (1/m)/√s
  double max_speed_m_s{20.0};                 // divergence
  double max_position_sigma_m{20.0};          // divergence
  // Divergence by lost tracks (Bloesch's "many new initialisations"): a
  // landmark with established_updates good updates is established; fewer
  // than min_established_landmarks of them for max_unestablished_s, while at
  // least that many were inserted, mean new landmarks no longer survive — the
  // filter is lost even if it is confident.  A camera with nothing to see (a
  // dark visible frame) inserts nothing and is not lost.  (Counting
  // insertions instead read the normal turnover of fast forward flight, and
  // the refill after a reset, as divergence.)
  int established_updates{10};
  int min_established_landmarks{2};
  double max_unestablished_s{1.0};
  EkfCameraParams visible;
  EkfCameraParams thermal{32.0, 12.0, 15.0, 0.1, 2.0, 24.0, 0.5, true};

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled);
    v("max_landmarks", max_landmarks, InRange(1, 200));
    v("max_landmarks_per_camera", max_landmarks_per_camera, InRange(1, 200));
    v("patch", patch);
    v("max_iterations", max_iterations, InRange(1, 100));
    v("iteration_tolerance_px", iteration_tolerance_px, Positive());
    v("mahalanobis_gate", mahalanobis_gate, Positive());
    v("max_failures", max_failures, InRange(1, 1000));
    v("detect_free_fraction", detect_free_fraction, InRange(0.0, 1.0));
    v("initial_inverse_depth", initial_inverse_depth, InRange(0.0, 100.0));
    v("initial_inverse_depth_sigma", initial_inverse_depth_sigma, Positive());
    v("initial_bearing_sigma_px", initial_bearing_sigma_px, Positive());
    v("min_inverse_depth", min_inverse_depth, InRange(-1.0, 100.0));
    v("max_inverse_depth", max_inverse_depth, Positive());
    v("init_duration_s", init_duration_s, InRange(0.01, 60.0));
    v("initial_velocity_sigma", initial_velocity_sigma, Positive());
    v("initial_tilt_sigma", initial_tilt_sigma, Positive());
    v("initial_yaw_sigma", initial_yaw_sigma, Positive());
    v("initial_accel_bias_sigma", initial_accel_bias_sigma, Positive());
    v("initial_gyro_bias_sigma", initial_gyro_bias_sigma, Positive());
    v("extrinsic_rotation_sigma", extrinsic_rotation_sigma, NonNegative());
    v("extrinsic_translation_sigma", extrinsic_translation_sigma, NonNegative());
    v("extrinsic_rotation_walk", extrinsic_rotation_walk, NonNegative());
    v("extrinsic_translation_walk", extrinsic_translation_walk, NonNegative());
    v("bearing_walk", bearing_walk, NonNegative());
    v("inverse_depth_walk", inverse_depth_walk, NonNegative());
    v("max_speed_m_s", max_speed_m_s, Positive());
    v("max_position_sigma_m", max_position_sigma_m, Positive());
    v("established_updates", established_updates, InRange(1, 10000));
    v("min_established_landmarks", min_established_landmarks, InRange(0, 200));
    v("max_unestablished_s", max_unestablished_s, Positive());
    v("visible", visible);
    v("thermal", thermal);
  }
};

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
  double d_optimality{0.0};   // det(Σ_pose)^(1/6), the paper's Eq. 4
  double update_ms{0.0};      // CPU time of this frame's processing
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

  /// Propagates to the sample's time, processing any image that is due.
  void AddImu(const ImuSample& sample);
  /// Queues an image (processed once the IMU covers its exposure time).
  void AddImage(const Image& image);
  /// In-air re-initialisation (the safety monitor's): the pose and velocity
  /// are kept with a wide covariance, every landmark is dropped (the next
  /// frames insert new ones).
  void ReinitializeInAir(std::int64_t t_ns);

  bool initialized() const { return initialized_; }
  /// The current estimate (valid once initialized).
  Odometry Estimate() const;
  /// Reports and events since the last call.
  std::vector<FrameReport> TakeReports();
  std::vector<FilterEvent> TakeEvents();

  int inserted_total(int camera) const { return inserted_total_[static_cast<std::size_t>(camera)]; }
  int resets() const { return resets_; }
  bool diverged() const { return diverged_; }
  const FilterState& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return P_; }

 private:
  struct Track {
    MultilevelPatch patch;
    Eigen::Matrix3d R_W_C0{Eigen::Matrix3d::Identity()};  // the camera when the patch was extracted
    Eigen::Vector3d p_W_C0{Eigen::Vector3d::Zero()};      // (estimated pose)
    int failures{0};
    int updates{0};  // good updates since insertion
  };
  struct CameraRuntime {
    bool enabled{false};
    CameraModel model{CameraIntrinsics{}};
    EkfCameraParams params;
    double time_offset_s{0.0};
    EntropyMaskTracker mask{EntropyMaskParams{}, true};
    std::vector<CornerCandidate> last_candidates;
    std::vector<std::uint8_t> last_data;
    std::int64_t last_active_ns{0};
    bool suspended{false};
    bool dropped{false};
  };

  /// The image's exposure time on the IMU clock: stamp − its camera's offset.
  std::int64_t ExposureNs(const Image& image) const;
  void Initialize(std::int64_t t_ns);
  void PropagateTo(std::int64_t t_ns, const ImuSample& sample);
  void ProcessImage(const Image& image);
  bool UpdateLandmark(int slot, const ImagePyramid& pyramid, int camera);
  /// Camera c's estimated pose in W: R_W_B·R_B_C and p_W + R_W_B·p_B_C.
  void CameraPose(int camera, Eigen::Matrix3d* R_W_C, Eigen::Vector3d* p_W_C) const;
  void InsertLandmarks(int camera, const cv::Mat& image, const ImagePyramid& pyramid, FrameReport& report);
  void RemoveLandmark(int slot);
  void DropCamera(int camera, std::int64_t t_ns, const std::string& why);
  void CheckHealth(std::int64_t t_ns);
  void ResetCovariance();
  /// After a static start: the tilt and accelerometer-bias covariance that
  /// the mean specific force leaves (correlated, see ekf.cc).
  void SetStaticTiltAndBiasCovariance();
  void Log(std::int64_t t_ns, const std::string& text);

  EkfParams params_;
  ImuNoiseParams imu_;
  ProcessNoise noise_;
  CornerParams corners_;
  std::array<CameraRuntime, kCameras> cams_;
  Eigen::Vector3d start_p_W_;
  double start_yaw_;

  bool initialized_{false};
  std::vector<ImuSample> init_samples_;
  std::int64_t t_ns_{0};
  std::optional<ImuSample> last_sample_;
  FilterState x_;
  FilterState last_good_;  // after the last frame with a finite state
  Eigen::MatrixXd P_;
  Transition transition_;  // of the last IMU step, kept so that its storage is reused
  Eigen::MatrixXd F_P_;    // PropagateCovariance's workspace
  std::vector<Track> tracks_;
  std::deque<Image> queue_;  // time order of exposure
  std::vector<FrameReport> reports_;
  std::vector<FilterEvent> events_;
  std::array<int, kCameras> inserted_total_{};
  std::int64_t last_established_ns_{0};  // the last frame with enough established landmarks
  int inserted_since_established_{0};     // landmarks inserted since that frame
  int resets_{0};
  long next_landmark_id_{0};
  bool diverged_{false};
};

/// The pixel of a landmark in its camera, u = π(μ), and ∂u/∂δμ = ∂π/∂p·(−[μ]×·N);
/// false when it does not project into the image.
bool ProjectLandmark(const CameraModel& model, const LandmarkState& l, Eigen::Vector2d* uv,
                     Eigen::Matrix2d* d_uv_d_mu = nullptr);

/// The affine warp W of a landmark's patch (ROVIO's patch warping, from the
/// geometry since the patch was extracted): a point next to the landmark,
/// at pixel offset δ from it in the extraction camera C0 and at the same
/// distance d from C0, is at offset W·δ in the current camera C:
///   X(δ) = d·b(u0 + δ) (in C0),   u(δ) = π(R_C_C0·X(δ) + p_C_C0),
///   W = ∂u/∂δ = ∂π/∂p(p_C) · R_C_C0 · d · ∂b/∂u(u0),
/// with p_C the landmark in C, its point in C0 p0 = R_C0_C·p_C + p_C0_C,
/// d = |p0|, u0 = π(p0), and b(u) the unit ray of pixel u,
///   ∂b/∂u = (I − b·bᵀ)/|n| · [I₂; 0] · (∂x_d/∂x_n)⁻¹ · diag(1/f_x, 1/f_y),  n = (x_n, 1).
/// (R_C0_C, p_C0_C) is the current camera's pose in C0.  False when the
/// point is behind either camera.
bool PatchWarp(const CameraModel& model, const Eigen::Vector3d& p_C, const Eigen::Matrix3d& R_C0_C,
               const Eigen::Vector3d& p_C0_C, Eigen::Matrix2d* warp);

/// det(Σ)^(1/n) of an n×n covariance (the D-optimality criterion).
double DOptimality(const Eigen::MatrixXd& covariance);

}  // namespace murk::estimator
