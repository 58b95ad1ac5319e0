// The photometric update of one landmark (ROVIO's direct update): an
// iterated EKF on the QR-reduced patch error of estimator/patch.h.
//
// Measurement model.  The image is processed at t̂ = stamp − t̂_d, t̂_d the
// camera's estimated time offset; the true exposure is earlier by δt_d.
// The landmark's bearing at t̂ is μ = R(q_μ)·e_z; as the point moves,
// ṗ_C = −ω_C × p_C − v_C (propagation.h: ω_C, v_C the camera's rate and
// velocity in C).  At the exposure the landmark is l' = the landmark
// carried from t̂ back to t̂ − δt_d through the camera's measured rates
// (OffsetMotion: the IMU's intervals, each held, as the propagation does),
// and the predicted pixel is
//   u = π(μ'),   μ' the bearing of l' = Carry(l, −δt_d).
// π is homogeneous of degree 0, so the pixel velocity at the exposure is
//   u̇' = ∂π/∂p(μ')·(−ω_C(t̂ − δt_d) × μ' − ρ'·v_C),
// and on the landmark's bearing error δμ (ekf_state.h) and on δt_d
//   ∂u/∂δμ = ∂π/∂p(μ')·(−[μ']×·N')·∂δμ'/∂δμ,   N' = R(q_μ')·[e_x e_y],   ∂u/∂δt_d = −u̇'
// (∂δμ'/∂δμ the carry's Jacobian, LandmarkStep; u̇''s own dependence on the
// state times δt_d is second order).  With one rate over the offset this
// is u ≈ π(μ) − u̇·δt_d to first order, but the rate of a camera that
// starts to move changes within tens of ms: the first-order model, with u̇
// at t̂, misstated the motion over a 45-ms offset by several pixels at the
// start of a walk and drove t̂_d off with false confidence.  The patch's
// reduced equation at u (patch.h) is A·Δu ≈ −b, so the 2-D measurement b
// has the Jacobian
//   H = A·[∂u/∂δμ, ∂u/∂δt_d]
// on (δμ, δt_d) and zero elsewhere.
//
// Iterated EKF on δ = (δμ, δt_d) (P_δδ their 3×3 covariance, σ² = max(σ_I², σ̂²)):
//   S = H·P_δδ·Hᵀ + σ²·I,   r = −b(δ_i) + H·δ_i,   δ_{i+1} = P_δδ·Hᵀ·S⁻¹·r
// until the pixel step |∂u/∂δ·(δ_{i+1} − δ_i)| is below
// `iteration_tolerance_px`; then the gates (Mahalanobis r·S⁻¹·r, the mean
// absolute residual, the gain α) and K = P·Hᵀ·S⁻¹ on the whole state.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "estimator/ekf_params.h"
#include "estimator/ekf_state.h"
#include "estimator/patch.h"
#include "estimator/propagation.h"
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

/// The pixel velocity of a landmark, u̇ = ∂π/∂p(μ)·(−ω_C × μ − ρ·v_C), with
/// ω_C, v_C its camera's rate and velocity in C (CameraMotionOf).
Eigen::Vector2d PixelVelocity(const CameraModel& model, const LandmarkState& l, const Eigen::Vector3d& omega_C,
                              const Eigen::Vector3d& v_C);

/// The body rate around an image's processing time t̂: ω_B,k = ω_m − b̂_g
/// (the mean of the interval's two samples) on (s_k, s_k+1], s in seconds
/// from t̂, increasing.  Before the first and after the last interval the
/// nearest one's rate holds; an empty history is a constant `omega_B`.
struct RateHistory {
  std::vector<double> bounds_s;           // n + 1 interval bounds
  std::vector<Eigen::Vector3d> omega_B;   // n rates
};

/// A camera's motion over its time offset's error: the rates of a
/// RateHistory in C, ω_C,k = R_C_B·ω_B,k, and its velocity v_C at t̂.
class OffsetMotion {
 public:
  /// One rate throughout (ω_C, v_C).
  OffsetMotion(const Eigen::Vector3d& omega_C, const Eigen::Vector3d& v_C);
  /// Camera c's, from the state's extrinsics and velocity (CameraMotionOf);
  /// `omega_B` is the rate at t̂, used where `rates` is empty.
  OffsetMotion(const FilterState& x, int camera, const RateHistory& rates, const Eigen::Vector3d& omega_B);
  /// ω_C at t̂ + s.
  Eigen::Vector3d RateAt(double s) const;
  const Eigen::Vector3d& v_C() const { return v_C_; }
  /// The landmark carried from t̂ to t̂ + s through the rates (s < 0: back in
  /// time), interval by interval with PropagateLandmark, and ∂(δμ', δρ') on
  /// (δμ, δρ); s = 0 gives l and the identity.
  LandmarkStep Carry(const LandmarkState& l, double s) const;

 private:
  /// The interval (s_k, s_k+1] that holds s (the end ones beyond the
  /// bounds), and [s_k, s_k+1), the one a walk forward from s enters.
  int IntervalEnding(double s) const;
  int IntervalStarting(double s) const;

  std::vector<double> bounds_s_;
  std::vector<Eigen::Vector3d> omega_C_;
  Eigen::Vector3d v_C_;
};

/// The measurement of landmark `l` at the iterate δ = (δμ, δt_d)
/// (q_μ ← Exp(N·δμ)·q̂_μ): its pixel u = π(μ') at the exposure, ∂u/∂δ =
/// [∂u/∂δμ, −u̇'] (above), the patch's reduced equation at u and
/// H = A·∂u/∂δ.
struct PhotometricMeasurement {
  Eigen::Vector2d uv{Eigen::Vector2d::Zero()};
  Eigen::Matrix<double, 2, 3> d_uv{Eigen::Matrix<double, 2, 3>::Zero()};
  PhotometricLinearization lin;
  Eigen::Matrix<double, 2, 3> H{Eigen::Matrix<double, 2, 3>::Zero()};
};
/// False when the iterate does not project into the image or is not finite
/// (H is then not set).
bool MeasureLandmark(const CameraModel& model, const LandmarkState& l, const Eigen::Vector3d& delta,
                     const OffsetMotion& motion, const ImagePyramid& pyramid, const MultilevelPatch& patch,
                     const Eigen::Matrix2d& warp, const PatchParams& params, double huber_k,
                     PhotometricMeasurement* m);

enum class UpdateOutcome {
  kUpdated,    // the state took the update
  kRejected,   // the warp, the fit or a gate refused it: nothing changed
  kLeftImage,  // an iterate left the image: nothing changed, the landmark should go
};

/// One landmark's iterated update from `pyramid` of its camera
/// (x.landmarks[slot].camera); `omega_B` is the body rate ω_m − b̂_g at the
/// image's time and `rates` the rates around it (RateHistory).
UpdateOutcome UpdateLandmark(const EkfParams& params, const CameraModel& model, int slot, const ImagePyramid& pyramid,
                             const PatchView& view, const Eigen::Vector3d& omega_B, const RateHistory& rates,
                             FilterState& x, Eigen::MatrixXd& P);

}  // namespace murk::estimator
