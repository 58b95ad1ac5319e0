// The filter's state and its error-state layout (docs/estimator.md).
//
// Robot: p (B in W), v (velocity of B in W), q = q_W_B (Hamilton), b_a, b_g;
// per camera c: q_B_C and p_B_C (extrinsics) and t_d, its time offset
// (stamp − true exposure, s).  Landmarks, robocentric in
// their owner camera: a unit bearing μ = R(q_μ)·e_z and an inverse depth ρ
// (the point is p_C = μ/ρ).
//
// Error state δx (box-plus x ⊞ δx):
//   δp      [0, 3)    p = p̂ + δp
//   δv      [3, 6)    v = v̂ + δv
//   δθ      [6, 9)    R_W_B = Exp(δθ)·R̂_W_B            (world-frame error)
//   δb_a    [9, 12)   b_a = b̂_a + δb_a
//   δb_g    [12, 15)  b_g = b̂_g + δb_g
//   camera c (c = 0 visible, 1 thermal), at 15 + 7c:
//     δφ_c  [+0, +3)  R_B_C = Exp(δφ_c)·R̂_B_C           (body-frame error)
//     δt_c  [+3, +6)  p_B_C = p̂_B_C + δt_c
//     δt_d  [+6]      t_d = t̂_d + δt_d                   (time offset, s)
//   landmark i at 29 + 3i:
//     δμ    [+0, +2)  q_μ = Exp(N(q̂_μ)·δμ)·q̂_μ,  N(q_μ) = R(q_μ)·[e_x e_y]
//     δρ    [+2]      ρ = ρ̂ + δρ
// The pool has a fixed number of slots; a free slot keeps zero covariance.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "models/messages.h"

namespace murk::estimator {

constexpr int kCameras = kCameraCount;  // indexed by IndexOf(CameraId)
constexpr int kP = 0, kV = 3, kTheta = 6, kBa = 9, kBg = 12;
constexpr int kRobotDim = 15;
constexpr int kCameraDim = 7;
constexpr int kTimeOffset = 6;  // δt_d within a camera's block
constexpr int kLandmarkStart = kRobotDim + kCameras * kCameraDim;  // 29
constexpr int kLandmarkDim = 3;
inline constexpr int CameraIndex(int c) { return kRobotDim + kCameraDim * c; }
inline constexpr int TimeOffsetIndex(int c) { return CameraIndex(c) + kTimeOffset; }
inline constexpr int LandmarkIndex(int i) { return kLandmarkStart + kLandmarkDim * i; }

struct Extrinsics {
  Eigen::Quaterniond q_B_C{Eigen::Quaterniond::Identity()};
  Eigen::Vector3d p_B_C{Eigen::Vector3d::Zero()};
  double time_offset_s{0.0};  // t_d: stamp − true exposure time
};

struct LandmarkState {
  bool active{false};
  int camera{0};
  long id{0};
  Eigen::Quaterniond q_mu{Eigen::Quaterniond::Identity()};
  double rho{0.0};

  Eigen::Vector3d bearing() const { return q_mu * Eigen::Vector3d::UnitZ(); }
  /// N(q_μ): the two tangent directions of the bearing's 2-DoF error.
  Eigen::Matrix<double, 3, 2> Tangent() const { return q_mu.toRotationMatrix().leftCols<2>(); }
};

struct FilterState {
  Eigen::Vector3d p_W{Eigen::Vector3d::Zero()};
  Eigen::Vector3d v_W{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond q_W_B{Eigen::Quaterniond::Identity()};
  Eigen::Vector3d b_a{Eigen::Vector3d::Zero()};
  Eigen::Vector3d b_g{Eigen::Vector3d::Zero()};
  std::array<Extrinsics, kCameras> cameras;
  std::vector<LandmarkState> landmarks;  // fixed number of slots

  int dim() const { return kLandmarkStart + kLandmarkDim * static_cast<int>(landmarks.size()); }
};

/// Rotates a bearing's quaternion by the smallest rotation taking its
/// bearing to `mu_new` (unit), so that its tangent basis moves smoothly.
void SetBearing(LandmarkState& l, const Eigen::Vector3d& mu_new);

/// x ⊞ δx (δx of size x.dim()).
FilterState BoxPlus(const FilterState& x, const Eigen::VectorXd& dx);
/// a ⊟ b: the δx with b ⊞ δx = a (same slots active in both).
Eigen::VectorXd BoxMinus(const FilterState& a, const FilterState& b);
/// The 2-D tangent difference of two bearings: N(b)ᵀ·θ with θ the smallest
/// rotation taking μ_b to μ_a.
Eigen::Vector2d BearingMinus(const Eigen::Vector3d& mu_a, const LandmarkState& b);

/// Camera c's pose in W: R_W_C = R_W_B·R_B_C, p_W_C = p_W + R_W_B·p_B_C.
void CameraPose(const FilterState& x, int camera, Eigen::Matrix3d* R_W_C, Eigen::Vector3d* p_W_C);

/// False if any robot entry or any active landmark is NaN or infinite.
bool AllFinite(const FilterState& x);

}  // namespace murk::estimator
