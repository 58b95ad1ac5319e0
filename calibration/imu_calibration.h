// The rotation and time offset between a camera and the IMU, from the
// camera's orientations (target poses) and the gyro's rates.
//
// Frames: B the IMU's (murk's body frame), C the camera's, T the target's,
// fixed in the world.  A frame stamped s was exposed at IMU time s − t_d
// (t_d: murk's time_offset_s, stamp − exposure; Kalibr's timeshift_cam_imu
// is −t_d).  R_B_C is the camera's rotation in B (the rotation of T_BS).
//
// Between frames k and l the camera turned by
//   ΔR_C(k, l) = R_T_C(k)ᵀ·R_T_C(l)                       (measured, from the poses)
//            = R_B_Cᵀ · ΔR_B(s_k − t_d, s_l − t_d) · R_B_C     (predicted)
// where ΔR_B(a, b) is the gyro's integral in B from a to b,
//   ΔR_B(a, b) = Π_j Exp((ω(m_j) − b_g)·δ_j),
// over the sub-intervals [u_j, u_j + δ_j] of [a, b] cut at the gyro's
// sample times, ω linearly interpolated between samples at the midpoints
// m_j, and b_g the gyro's bias (constant over a calibration).
//
// Three steps:
//  1. The time offset that maximises the correlation of the rates' norms,
//     |ω_C(k)| = |Log ΔR_C(k, k+1)| / (s_{k+1} − s_k) at the midpoint
//     time against |ω_B| there − t_d (norms do not depend on R_B_C), on a
//     1 ms grid refined by a parabola through the peak.
//  2. The rotation that best maps one set of rates onto the other (Kabsch):
//     R_B_C = argmin Σ_k |R_B_C·ω_C(k) − ω_B(m_k − t_d)|².
//  3. Both, with b_g, refined in one Ceres problem with the residuals
//     r(k, l) = Log(ΔR_C(k, l)_measuredᵀ · ΔR_C(k, l)_predicted)   [rad]
//     for pairs (k, l = k + span), span in `spans`, the cost Σ ρ(|r|²) with
//     Huber's ρ.  After a first solve, pairs with |r| > outlier_factor·RMS
//     are dropped and the problem is solved again.  1σ from
//     ceres::Covariance, (JᵀJ)⁻¹ scaled by s² = Σ|r|² / (3N − 7).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "models/messages.h"

namespace murk::calibration {

/// The camera's orientation at one frame: R_T_C, stamped s_ns (the camera's clock).
struct CameraOrientation {
  std::int64_t s_ns{0};
  Eigen::Quaterniond q_T_C{Eigen::Quaterniond::Identity()};
};

struct ImuCalibrationParams {
  double max_offset_s{0.2};       // step 1 searches t_d in ±this
  std::vector<int> spans{1, 4};   // step 3's pairs (k, k + span)
  double max_gap_s{0.2};          // frames further apart than this × span are not paired
  double huber_rad{0.01};
  double outlier_factor{3.0};
  int max_iterations{100};
};

struct ImuCalibration {
  // Steps 1 and 2.
  double correlation_offset_s{0.0};
  double correlation{0.0};  // Pearson's ρ of the rates' norms at that offset
  Eigen::Matrix3d kabsch_R_B_C{Eigen::Matrix3d::Identity()};
  // Step 3.
  Eigen::Matrix3d R_B_C{Eigen::Matrix3d::Identity()};
  double time_offset_s{0.0};
  Eigen::Vector3d gyro_bias{Eigen::Vector3d::Zero()};
  Eigen::Vector3d rotation_sigma_rad{Eigen::Vector3d::Zero()};  // 1σ of the rotation error, about B's axes
  double time_offset_sigma_s{0.0};
  Eigen::Vector3d gyro_bias_sigma{Eigen::Vector3d::Zero()};
  double rms_rad{0.0};  // sqrt(mean |r|²) over the inlying pairs
  int pairs_used{0};
  int pairs_dropped{0};
  int iterations{0};
  bool converged{false};
  // Per frame pair (k, k+1) with both orientations: the midpoint stamp [ns],
  // the camera's rate rotated into B, R_B_C·ω_C, and the gyro's ω_B − b_g at
  // the midpoint − t_d [rad/s], at the solution.  What report plots.
  struct Rate {
    std::int64_t s_ns;
    Eigen::Vector3d camera_B;
    Eigen::Vector3d gyro_B;
  };
  std::vector<Rate> rates;
};

/// The calibration (steps 1–3).  Throws ConfigError (naming `what`) when the
/// data cannot determine it: fewer than 10 frame pairs, the gyro not
/// covering the frames, a correlation below 0.5, or too little rotation
/// about some axis.
ImuCalibration CalibrateCameraImu(const std::vector<CameraOrientation>& camera, const std::vector<ImuSample>& imu,
                                  const std::string& what, const ImuCalibrationParams& params = {});

/// ΔR_B(a, b) (the file comment's) from `imu` (time order), a and b in s
/// after t0_ns, inside the samples' span.
Eigen::Quaterniond IntegrateGyro(const std::vector<ImuSample>& imu, std::int64_t t0_ns, double a, double b,
                                 const Eigen::Vector3d& gyro_bias);

}  // namespace murk::calibration
