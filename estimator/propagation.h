// IMU-driven propagation of the filter state and its covariance over one
// IMU interval dt with the sample held (a = f_m − b_a, ω = ω_m − b_g):
//
//   p' = p + v·dt + ½(R·a + g)·dt²     v' = v + (R·a + g)·dt     R' = R·Exp(ω·dt)
//   biases, extrinsics and time offsets constant (random walks)
//
// Landmarks move with their camera (robocentric).  With the camera's rate
// and its mid-interval velocity in C (v_m = v + ½(R·a + g)·dt, as p' uses),
//   ω_C = R_B_Cᵀ·ω,    v_C = R_B_Cᵀ·(Rᵀ·v_m + ω × p_B_C),
// a point p_C = μ/ρ becomes p_C' = ΔRᵀ·(p_C − v_C·dt), ΔR = Exp(ω_C·dt), so
// with w = ΔRᵀ·(μ − ρ·v_C·dt):
//   μ' = w/|w|,    ρ' = ρ/|w|
// (no division by ρ: a landmark at infinity, ρ = 0, only rotates).
//
// Error-state transition (docs/estimator.md): x' ⊟ x̂' ≈ F·(x ⊟ x̂) + G·n.
// Robot rows, with R and a at the start of the step:
//   ∂δp'/∂δv = I·dt, ∂δp'/∂δθ = −½[R·a]×dt², ∂δp'/∂δb_a = −½R·dt²
//   ∂δv'/∂δθ = −[R·a]×dt,  ∂δv'/∂δb_a = −R·dt,   ∂δθ'/∂δb_g = −R'·J_r(ω·dt)·dt
// Landmark rows (w, x = μ − ρ·v_C·dt, N' the new tangent basis):
//   ∂δμ'/∂w = N'ᵀ[μ']×/|w|,  ∂ρ'/∂w = −ρ·wᵀ/|w|³,  ∂ρ'/∂ρ|_w = 1/|w|
//   ∂w/∂δμ = −ΔRᵀ[μ]×N,  ∂w/∂ρ = −ΔRᵀ·v_C·dt,  ∂w/∂v_C = −ρ·dt·ΔRᵀ,
//   ∂w/∂ω_C = ΔRᵀ[x]×·J_r(−ω_C·dt)·dt
// and through ω_C, v_C on δv, δθ, δb_g and the owner camera's δφ, δt:
//   ∂v_C/∂δv = R_B_Cᵀ Rᵀ, ∂v_C/∂δθ = R_B_Cᵀ Rᵀ([v_m]× − ½[R·a]×·dt),
//   ∂v_C/∂δb_a = −½R_B_Cᵀ·dt, ∂v_C/∂δb_g = R_B_Cᵀ[p_B_C]×,
//   ∂v_C/∂δt = R_B_Cᵀ[ω]×, ∂v_C/∂δφ = R_B_Cᵀ[Rᵀv_m + ω × p_B_C]×,
//   ∂ω_C/∂δb_g = −R_B_Cᵀ,  ∂ω_C/∂δφ = R_B_Cᵀ[ω]×.
// The gyro's white noise enters exactly as −δb_g does, the accelerometer's
// as −δb_a.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "estimator/ekf_state.h"
#include "models/imu_spec.h"

namespace murk::estimator {

using RobotMatrix = Eigen::Matrix<double, kLandmarkStart, kLandmarkStart>;
using Matrix3xRobot = Eigen::Matrix<double, 3, kLandmarkStart>;

/// A camera's rate and velocity in its own frame, with their Jacobians on
/// the robot and camera error (the first kLandmarkStart error coordinates).
struct CameraMotion {
  Eigen::Vector3d omega_C, v_C;
  Matrix3xRobot d_omega_C, d_v_C;
};
/// `omega_B` is the bias-corrected rate ω_m − b̂_g.
CameraMotion CameraMotionOf(const FilterState& x, int camera, const Eigen::Vector3d& omega_B);

/// One landmark over dt: the new landmark and ∂(δμ', δρ') on (δμ, δρ), ω_C, v_C.
struct LandmarkStep {
  LandmarkState next;
  Eigen::Matrix3d d_landmark, d_omega_C, d_v_C;
};
LandmarkStep PropagateLandmark(const LandmarkState& l, const Eigen::Vector3d& omega_C,
                               const Eigen::Vector3d& v_C, double dt);

/// The transition of one step: F's robot block, each active landmark's rows
/// (on the robot block and on itself), and the white-noise inputs.
struct Transition {
  RobotMatrix F_robot{RobotMatrix::Identity()};
  std::vector<Matrix3xRobot> F_landmark_robot;  // per slot (zero when free)
  std::vector<Eigen::Matrix3d> F_landmark;
  Eigen::Matrix3d G_theta_gyro, G_v_accel, G_p_accel;
  double dt{0.0};
};

/// The mean after one IMU interval and, optionally, its transition.
FilterState Propagate(const FilterState& x, const Eigen::Vector3d& omega_m, const Eigen::Vector3d& f_m,
                      double dt, Transition* transition = nullptr);

/// Extra random walks the IMU model does not have (per √s).
struct ProcessNoise {
  ImuNoiseParams imu;
  double extrinsic_rotation_rad_rts{0.0};     // 0 freezes the extrinsics
  double extrinsic_translation_m_rts{0.0};
  double bearing_rad_rts{1e-3};
  double inverse_depth_rts{1e-3};
  std::array<double, kCameras> time_offset_s_rts{};  // per camera, s/√s; 0 freezes it
};

/// P ← F·P·Fᵀ + Q, using F's structure (robot block, block-diagonal
/// landmark part): O((29 + 3n)·n) per landmark instead of a dense product,
/// and P' = P'ᵀ: a landmark's columns are formed from its own row block
/// down and mirrored above it (exact mirrors off the 3×3 diagonal blocks),
/// which halves the landmark work.
/// `workspace`, if given, holds the intermediate F·P between calls (no
/// allocation per step); its contents on entry do not matter.
void PropagateCovariance(Eigen::MatrixXd& P, const FilterState& x, const Transition& t,
                         const ProcessNoise& noise, const std::array<bool, kCameras>& extrinsics_online,
                         Eigen::MatrixXd* workspace = nullptr);

}  // namespace murk::estimator
