// Camera calibration as one non-linear least-squares problem (Ceres, with
// automatic derivatives): the intrinsics and distortion of one or more
// cameras, the pose of the target in every frame, and the cameras'
// extrinsics to the first, from target corners seen in the images.
//
// Unknowns: per camera c, k_c = [fu, fv, cu, cv] and d_c (models/camera_model.h);
// per frame f, the target's pose in camera 0, T_C0_T(f) = (aa_C0_T, p_C0_T);
// per camera c > 0, T_C0_Cc = (aa_C0_Cc, p_C0_Cc) (camera 0's is the identity).
// An observation of target corner p_T in camera c of frame f at pixel z has
// the residual
//   r = π(k_c, d_c, T_C0_Ccᵀ·T_C0_T(f)·p_T) − z                   [px]
// and the cost is Σ ρ(|r|²) with Huber's ρ (quadratic up to huber_px).
//
// Outliers: after a first solve, observations with |r| > outlier_factor·RMS
// are removed and the problem is solved again (RMS, below, over the rest).
// The 1σ of the parameters come from ceres::Covariance at the solution,
// (JᵀJ)⁻¹ scaled by the residual variance s² = Σ|r|² / (2N − P), N the
// inlying observations and P the parameters.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "calibration/transform_point.h"
#include "models/camera_model.h"
#include "calibration/target.h"

namespace murk::calibration {

/// One camera's calibration: model, image size, intrinsics and distortion.
struct CameraParams {
  DistortionModel model{DistortionModel::kRadTan};
  int width{0}, height{0};
  std::array<double, 4> k{};  // fu, fv, cu, cv [px]
  std::array<double, 4> d{};  // radtan: k1, k2, p1, p2; equidistant: k1..k4
};

/// The filter's intrinsics (models/camera_model.h) of a calibrated camera,
/// and back: the same model, pinhole and four coefficients.
CameraIntrinsics ToIntrinsics(const CameraParams& c);
CameraParams FromIntrinsics(const CameraIntrinsics& k);

/// Corner `corner_id` of the target seen by camera `camera` in frame `frame` at uv.
struct Observation {
  int frame{0};
  int camera{0};
  int corner_id{0};
  Eigen::Vector2d uv{Eigen::Vector2d::Zero()};
};

/// The problem and its starting point.
struct RigProblem {
  std::vector<CameraParams> cameras;
  std::vector<Eigen::Isometry3d> T_C0_C;   // per camera; [0] must be the identity
  std::vector<Eigen::Isometry3d> T_C0_T;   // per frame
  std::vector<Observation> observations;
};

struct SolveParams {
  double huber_px{1.0};
  double outlier_factor{3.0};  // |r| > this × RMS after the first solve: an outlier
  int max_iterations{200};
};

/// The solution with its uncertainty.
struct RigSolution {
  std::vector<CameraParams> cameras;
  std::vector<Eigen::Isometry3d> T_C0_C;
  std::vector<Eigen::Isometry3d> T_C0_T;
  // 1σ per camera: [σ fu, σ fv, σ cu, σ cv, σ d0..d3].
  std::vector<std::array<double, 8>> sigma_camera;
  // Per camera: the 6×6 covariance of (aa_C0_C [rad], p_C0_C [m]); zero for camera 0.
  std::vector<Eigen::Matrix<double, 6, 6>> covariance_T_C0_C;
  std::vector<Eigen::Vector2d> residual_px;  // per observation, π(…) − z
  std::vector<bool> inlier;                  // per observation
  double rms_px{0.0};                        // sqrt(mean |r|²) over the inliers
  int iterations{0};
  bool converged{false};
};

/// Solves `problem` (see the file comment).  Throws ConfigError when the
/// covariance cannot be computed (the views do not determine the parameters).
RigSolution SolveRig(const Target& target, const RigProblem& problem, const SolveParams& params = {});

/// The target's pose in a camera of known calibration, T_C_T, from one
/// view's detection: OpenCV's planar PnP (IPPE) on the undistorted corners,
/// then the reprojection error of the file comment minimised over the six
/// pose parameters alone (Ceres, Huber), corners beyond outlier_factor ×
/// RMS dropped and solved again.  `rms_px` (if given) gets the RMS of the
/// remaining corners' residuals, `outliers` how many were dropped.  Needs
/// at least 4 corners.
Eigen::Isometry3d SolveTargetPose(const Target& target, const CameraParams& camera, const Detection& detection,
                                  double* rms_px = nullptr, int* outliers = nullptr, const SolveParams& params = {});

/// Residual RMS sqrt(mean |r|²) of `observations` for the given parameters
/// (all observations, no robust loss).
double ReprojectionRms(const Target& target, const RigProblem& problem);

}  // namespace murk::calibration
