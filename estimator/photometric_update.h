// The photometric update of one landmark (ROVIO's direct update): an
// iterated EKF on the QR-reduced patch error of estimator/patch.h.
//
// Measurement model.  The landmark's pixel in its camera is u = π(μ), with
// μ = R(q_μ)·e_z its bearing, and on the bearing error δμ (ekf_state.h)
//   ∂u/∂δμ = ∂π/∂p(μ)·(−[μ]×·N),   N = R(q_μ)·[e_x e_y].
// The patch's reduced equation at u (patch.h) is A·Δu ≈ −b, so the 2-D
// measurement b has the Jacobian
//   H = A·∂u/∂δμ
// on the landmark's two bearing coordinates and zero elsewhere.
//
// Iterated EKF (P_μμ the bearing's 2×2 covariance, σ² = max(σ_I², σ̂²)):
//   S = H·P_μμ·Hᵀ + σ²·I,   r = −b(μ̂ ⊞ δ_i) + H·δ_i,   δ_{i+1} = P_μμ·Hᵀ·S⁻¹·r
// until the pixel step |∂u/∂δμ·(δ_{i+1} − δ_i)| is below
// `iteration_tolerance_px`; then the gates (Mahalanobis r·S⁻¹·r, the mean
// absolute residual, the gain α) and K = P·Hᵀ·S⁻¹ on the whole state.
#pragma once

#include <Eigen/Core>

#include "estimator/ekf_params.h"
#include "estimator/ekf_state.h"
#include "estimator/patch.h"
#include "models/camera_model.h"

namespace murk::estimator {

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

/// A landmark's patch and the camera's estimated pose when it was cut (C0).
struct PatchView {
  MultilevelPatch patch;
  Eigen::Matrix3d R_W_C0{Eigen::Matrix3d::Identity()};
  Eigen::Vector3d p_W_C0{Eigen::Vector3d::Zero()};
};

/// The measurement of landmark `l` at the iterate μ̂ ⊞ δμ (q_μ ← Exp(N·δμ)·q̂_μ):
/// its pixel u, ∂u/∂δμ (at the iterate), the patch's reduced equation at u
/// and H = A·∂u/∂δμ.
struct PhotometricMeasurement {
  Eigen::Vector2d uv{Eigen::Vector2d::Zero()};
  Eigen::Matrix2d d_uv_d_mu{Eigen::Matrix2d::Zero()};
  PhotometricLinearization lin;
  Eigen::Matrix2d H{Eigen::Matrix2d::Zero()};
};
/// False when the iterate does not project into the image (H is then not set).
bool MeasureLandmark(const CameraModel& model, const LandmarkState& l, const Eigen::Vector2d& delta_mu,
                     const ImagePyramid& pyramid, const MultilevelPatch& patch, const Eigen::Matrix2d& warp,
                     const PatchParams& params, double huber_k, PhotometricMeasurement* m);

enum class UpdateOutcome {
  kUpdated,    // the state took the update
  kRejected,   // the warp, the fit or a gate refused it: nothing changed
  kLeftImage,  // an iterate left the image: nothing changed, the landmark should go
};

/// One landmark's iterated update from `pyramid` of its camera (x.landmarks[slot].camera).
UpdateOutcome UpdateLandmark(const EkfParams& params, const CameraModel& model, int slot, const ImagePyramid& pyramid,
                             const PatchView& view, FilterState& x, Eigen::MatrixXd& P);

}  // namespace murk::estimator
