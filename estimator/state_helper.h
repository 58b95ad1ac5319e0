// Every operation on the filter's covariance P, in one place (OpenVINS'
// StateHelper): the priors, landmark slots entering and leaving, the IMU
// step, the EKF update and the inflation after a reset.  Each takes the
// mean x and the covariance P explicitly; the error-state layout is
// estimator/ekf_state.h's.
#pragma once

#include <Eigen/Core>
#include <array>

#include "estimator/ekf_params.h"
#include "estimator/ekf_state.h"
#include "estimator/propagation.h"
#include "models/imu_spec.h"

namespace murk::estimator {

/// The prior after a start or a reset: P = diag(0 (δp), σ_v², σ_tilt², σ_tilt²,
/// σ_yaw², σ_ba², σ_bg², per camera σ_φ², σ_t² if its extrinsics are
/// estimated, else 0, and σ_td² if its time offset is, else 0, landmarks 0).  Position is the caller's (0 at take-off:
/// the world frame is the take-off pose).
void ResetCovariance(const EkfParams& params, Eigen::MatrixXd& P);

/// After a static start: the tilt and accelerometer-bias blocks the mean
/// specific force f̄ = R_W_Bᵀ·g_up + b_a over T = init_duration_s leaves.
/// f̄ fixes R̂ᵀ·[g_up]×·δθ + δb_a = n̄ (to first order, δθ the world-frame
/// attitude error, R̂ = R_W_B); in world axes β = R̂·δb_a:
///   β_x, β_y ~ σ_b (the bias prior) and δθ_x = −β_y/g, δθ_y = β_x/g,
///   β_z ~ σ_n = σ_a/√T (the mean's noise), δθ_z ~ σ_yaw,
/// so P_θθ = diag(σ_b² + σ_n², σ_b² + σ_n², 0)/g² + σ_yaw² e_z e_zᵀ,
/// P_bb = R̂ᵀ·diag(σ_b², σ_b², σ_n²)·R̂, P_θb = [[0, −σ_b²/g, 0], [σ_b²/g, 0, 0], 0]·R̂.
void SetStaticTiltAndBiasCovariance(const EkfParams& params, const ImuNoiseParams& imu,
                                    const Eigen::Quaterniond& q_W_B, Eigen::MatrixXd& P);

/// A new landmark in `slot`, its bearing read off an image of the camera
/// whose time offset has error index `time_offset_index`.  The image is
/// processed at t̂ = stamp − t̂_d, but the pixel u it was read at is the
/// point's pixel at the true exposure t̂ − δt_d (photometric_update.h), so
/// its pixel at t̂ is u + u̇·δt_d and the bearing's error is
///   δμ = a·δt_d + n,   a = (∂u/∂δμ)⁻¹·u̇,   n ~ N(0, σ_μ²·I₂),
/// and δρ ~ N(0, σ_ρ²) independent of the rest (σ_μ in rad).  Hence
///   P_μx = a·P_{t_d x} (every x but the landmark),
///   P_μμ = a·P_{t_d t_d}·aᵀ + σ_μ²·I₂,   P_ρρ = σ_ρ²,   P_ρx = 0.
/// `d_mu_d_td` is a; zero (a camera at rest, or t_d not estimated) gives
/// the landmark uncorrelated with the rest.  Without this correlation each
/// new landmark's bearing absorbs the offset's error and its next update
/// confirms t̂_d, however wrong: the filter grows confident in it.
void InsertLandmarkCovariance(int slot, double bearing_sigma_rad, double inverse_depth_sigma, int time_offset_index,
                              const Eigen::Vector2d& d_mu_d_td, Eigen::MatrixXd& P);

/// A slot freed: its rows and columns zero (a free slot keeps zero covariance).
void RemoveLandmarkCovariance(int slot, Eigen::MatrixXd& P);

/// One IMU interval dt with the sample (ω_m, f_m) held: x ← Propagate(x),
/// P ← F·P·Fᵀ + Q (estimator/propagation.h).  `transition` and `workspace`
/// are storage reused between steps.
void PropagateMeanAndCovariance(FilterState& x, Eigen::MatrixXd& P, const Eigen::Vector3d& omega_m,
                                const Eigen::Vector3d& f_m, double dt, const ProcessNoise& noise,
                                const std::array<bool, kCameras>& extrinsics_online, Transition* transition,
                                Eigen::MatrixXd* workspace);

/// The EKF update of a 2-D measurement with innovation r, its covariance S
/// and the cross-covariance P·Hᵀ:
///   K = P·Hᵀ·S⁻¹,   x ← x ⊞ K·r,   P ← P − K·S·Kᵀ,   P ← ½(P + Pᵀ).
void EkfUpdate(FilterState& x, Eigen::MatrixXd& P, const Eigen::Matrix<double, Eigen::Dynamic, 2>& P_Ht,
               const Eigen::Matrix2d& S, const Eigen::Vector2d& r);

/// The same update for a measurement of any dimension m (P_Ht n×m, S m×m, r m).
void EkfUpdate(FilterState& x, Eigen::MatrixXd& P, const Eigen::MatrixXd& P_Ht, const Eigen::MatrixXd& S,
               const Eigen::VectorXd& r);

/// Sets the position block's variances to σ² (after a divergence: the pose
/// is kept but no longer believed).
void InflatePosition(double sigma_m, Eigen::MatrixXd& P);

/// In-air re-initialisation: position, velocity and yaw lose what the
/// filter knew of them.  Their rows and columns are cleared (no
/// correlation left) and their variances set to max(current, σ²) with
/// σ = reinit_position_sigma_m, reinit_velocity_sigma_m_s,
/// reinit_yaw_sigma_rad; the tilt, the biases, the extrinsics and time
/// offsets keep their covariance (the remaining principal block, so P
/// stays positive semi-definite).
void InflateForReinitialization(const EkfParams& params, Eigen::MatrixXd& P);

/// P ← ½(P + Pᵀ) in place, bit for bit what the expression with a temporary gives.
void Symmetrize(Eigen::MatrixXd& P);

}  // namespace murk::estimator
