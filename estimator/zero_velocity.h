// Standstill detection and the zero-velocity update (ZUPT; ROVIO's "zero
// velocity update", ROVTIO's): while the vehicle stands still, vision does
// not observe its position (no parallax) and the IMU's integration drifts;
// the knowledge that it does not move holds the velocity, and the gyro then
// measures its own bias.
//
// Detection needs the images: at constant velocity the IMU alone reads as
// still (no rotation, specific force = gravity), the landmarks do not.  Per
// frame of camera c, with u_i the pixel of landmark i after this frame's
// update and u_i⁻ after the previous frame of c (the tracker's measured flow),
//   m = median_i |u_i − u_i⁻|                       (over landmarks in both, ≥ min_landmarks)
// and over the IMU samples since the previous processed frame (any camera)
//   w = |ω̄_m − b̂_g|,   s = √(tr Cov_k(f_m,k))
// (ω̄_m the mean gyro reading: rotor vibration spreads single samples by
// 0.02–0.04 rad/s on EuRoC's resting MAV, the mean by 6 mrad/s; s is the
// specific force's spread, vibration included).
// A frame is still if at least min_landmarks landmarks are in both frames,
// m ≤ max_pixel_motion_px, w ≤ max_rate_rad_s and s ≤ max_accel_std_m_s2,
// the IMU window being the samples since c's previous frame.  The vehicle
// is stationary while every camera that has delivered a frame had
// min_frames still frames in a row: a camera that cannot vouch (too few
// landmarks, a dark image) vetoes.  The thermal camera alone cannot tell a
// cruise from a standstill: flying at 0.3–1 m/s along the mine drift
// towards its far end, its median flow was as low as 0.06 px per frame
// (half resolution), below what EuRoC's resting MAV jitters (up to
// 0.54 px); the visible camera's was ≥ 1.1 px.  A steady hover (3–10 mm/s
// in the simulator) is, to both cameras and the IMU, a standstill as
// EuRoC's resting MAV's (2–7 mm/s): the detector fires in it.  So by
// default (until_first_motion) the update may engage only until the first
// frame that shows motion after initialisation — a vehicle standing before
// take-off, or a dataset that never moves — and never again in that run.
// It is off in the flight scenarios (on the ground before take-off the
// visible camera has no landmarks yet, so it would not engage anyway) and
// on in `murk replay` of a dataset murk did not record (docs/estimator.md).
//
// The update while stationary (ZeroVelocityUpdate): the pseudo-measurement
//   z = [0; ω̄_m] = h(x) + n,   h(x) = [v_W; b_g],
//   R = diag(σ_v²·I, (σ_gd²/T + σ_ω²)·I)
// with ω̄_m the mean gyro reading over the window of T seconds (at rest the
// true rate is zero, so ω̄_m − b_g is the gyro's white noise averaged, σ_gd
// its density) and σ_ω = rate_sigma_rad_s for what is left unmodelled
// (vibration, the earth's 7e-5 rad/s).  h is linear in the error state:
// H = [0 I 0 0 0 …] on (δv, δb_g), so one standard EKF update.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "estimator/ekf_state.h"
#include "models/params.h"

namespace murk::estimator {

/// `estimator.ekf.zero_velocity` (docs/estimator.md).
struct ZeroVelocityParams {
  bool enabled{false};               // off in flight scenarios, on in `murk replay` of datasets
  bool until_first_motion{true};     // only before the vehicle first moves: a hover passes for a standstill
  double max_pixel_motion_px{0.75};  // median landmark displacement between two frames of a camera
  int min_landmarks{3};              // landmarks in both frames for the median to count
  int min_frames{5};                 // consecutive still frames of each camera before it engages
  double max_rate_rad_s{0.05};       // |ω̄_m − b̂_g| over the window
  double max_accel_std_m_s2{2.5};    // √tr Cov(f_m) over the window (rotor vibration: up to 1.3)
  double velocity_sigma_m_s{0.01};   // σ_v of the pseudo-measurement v_W = 0
  bool update_gyro_bias{true};       // also ω̄_m − b_g = 0
  double rate_sigma_rad_s{5e-3};     // σ_ω, added to the averaged gyro noise: EuRoC's resting
                                     // MAV's 50 ms means of ω_m spread by 6.5 mrad/s (rotors)

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled);
    v("until_first_motion", until_first_motion);
    v("max_pixel_motion_px", max_pixel_motion_px, NonNegative());
    v("min_landmarks", min_landmarks, InRange(1, 200));
    v("min_frames", min_frames, InRange(1, 1000));
    v("max_rate_rad_s", max_rate_rad_s, Positive());
    v("max_accel_std_m_s2", max_accel_std_m_s2, Positive());
    v("velocity_sigma_m_s", velocity_sigma_m_s, Positive());
    v("update_gyro_bias", update_gyro_bias);
    v("rate_sigma_rad_s", rate_sigma_rad_s, Positive());
  }
};

/// A landmark's pixel in its camera's frame, by landmark id.
struct LandmarkPixel {
  long id{0};
  Eigen::Vector2d uv{Eigen::Vector2d::Zero()};
};

/// median |u_i − u_i⁻| over the ids in both lists, px; `*common` gets how
/// many there are (the median is 0 when none).
double MedianPixelMotion(const std::vector<LandmarkPixel>& previous, const std::vector<LandmarkPixel>& current,
                         int* common);

/// The IMU samples of one window: the mean gyro reading ω̄_m, the spread
/// √tr Cov(f_m) of the specific force, and the window's length.
class ImuWindow {
 public:
  /// A sample (ω_m rad/s, f_m m/s²) that ends an interval of dt_s.
  void Add(const Eigen::Vector3d& omega_m, const Eigen::Vector3d& f_m, double dt_s);
  void Clear() { *this = ImuWindow(); }
  int samples() const { return n_; }
  double duration_s() const { return duration_s_; }
  Eigen::Vector3d mean_omega_rad_s() const { return n_ > 0 ? Eigen::Vector3d(omega_sum_ / n_) : omega_sum_; }
  double accel_std_m_s2() const;

 private:
  int n_{0};
  double duration_s_{0.0};
  Eigen::Vector3d omega_sum_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d f_sum_{Eigen::Vector3d::Zero()};
  double f_sq_sum_{0.0};  // Σ |f|²
};

/// What one frame told the detector.
struct StillnessEvidence {
  double pixel_motion_px{0.0};  // m (0 without enough landmarks)
  int landmarks{0};             // in both frames
  double rate_rad_s{0.0};       // w
  double accel_std_m_s2{0.0};   // s
  bool still{false};            // this frame alone
  /// Enough landmarks to judge, and they (or the IMU) say it moves.
  bool moving(int min_landmarks) const { return landmarks >= min_landmarks && !still; }
};

/// The standstill detector (above): fed every processed frame, it keeps,
/// per camera, the previous frame's pixels and the run of still frames.
class ZeroVelocityDetector {
 public:
  explicit ZeroVelocityDetector(const ZeroVelocityParams& params) : params_(params) {}
  /// Camera c's frame with its landmarks' pixels after the update, the IMU
  /// window since the previous processed frame and the gyro bias estimate
  /// b̂_g; returns the evidence.
  StillnessEvidence AddFrame(int camera, std::vector<LandmarkPixel> pixels, const ImuWindow& imu,
                             const Eigen::Vector3d& b_g);
  /// Every camera seen so far has had min_frames still frames in a row.
  bool stationary() const;
  /// Forgets the previous frames (after a reset: the landmarks are new).
  void Restart();

 private:
  ZeroVelocityParams params_;
  std::array<std::vector<LandmarkPixel>, kCameras> previous_;
  std::array<bool, kCameras> seen_{};
  std::array<int, kCameras> still_frames_{};
};

/// The zero-velocity (and, if update_gyro_bias, zero-rate) update above,
/// x ⊞ K·r and P ← P − K·S·Kᵀ with `gyro_noise_density_rad_s_rthz` σ_gd and
/// the window's ω̄_m and T.
void ZeroVelocityUpdate(const ZeroVelocityParams& params, double gyro_noise_density_rad_s_rthz,
                        const ImuWindow& window, FilterState& x, Eigen::MatrixXd& P);

}  // namespace murk::estimator
