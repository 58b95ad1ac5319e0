#include "calibration/rig_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "models/params.h"

namespace murk::calibration {

CameraIntrinsics ToIntrinsics(const CameraParams& c) {
  CameraIntrinsics k;
  k.width = c.width;
  k.height = c.height;
  k.fx = c.k[0];
  k.fy = c.k[1];
  k.cx = c.k[2];
  k.cy = c.k[3];
  k.distortion = c.model;
  k.SetCoefficients(c.d);
  return k;
}

CameraParams FromIntrinsics(const CameraIntrinsics& k) {
  return {k.distortion, k.width, k.height, {k.fx, k.fy, k.cx, k.cy}, k.Coefficients()};
}

namespace {

// The residual of one observation in camera 0 (no extrinsic block) or in a
// camera c > 0 (with T_C0_Cc).
struct ReprojectionError {
  DistortionModel model;
  Eigen::Vector3d p_T;
  Eigen::Vector2d z;

  template <class T>
  bool Residual(const T* k, const T* d, const T* p_C, T* r) const {
    T uv[2];
    if (!ProjectPoint(model, k, d, p_C, uv)) return false;  // behind the camera: Ceres backs off
    r[0] = uv[0] - T(z.x());
    r[1] = uv[1] - T(z.y());
    return true;
  }
  template <class T>
  bool operator()(const T* k, const T* d, const T* aa_C0_T, const T* p_C0_T, T* r) const {
    const T p[3] = {T(p_T.x()), T(p_T.y()), T(p_T.z())};
    T p_C0[3];
    TransformPoint(aa_C0_T, p_C0_T, p, p_C0);
    return Residual(k, d, p_C0, r);
  }
  template <class T>
  bool operator()(const T* k, const T* d, const T* aa_C0_T, const T* p_C0_T, const T* aa_C0_C, const T* p_C0_C,
                  T* r) const {
    const T p[3] = {T(p_T.x()), T(p_T.y()), T(p_T.z())};
    T p_C0[3], p_C[3];
    TransformPoint(aa_C0_T, p_C0_T, p, p_C0);
    InverseTransformPoint(aa_C0_C, p_C0_C, p_C0, p_C);
    return Residual(k, d, p_C, r);
  }
};

// A pose as the two parameter blocks (angle-axis, translation), and back.
using PoseBlocks = std::array<double, 6>;
PoseBlocks ToBlocks(const Eigen::Isometry3d& T) {
  PoseBlocks b;
  const Eigen::AngleAxisd aa(T.linear());
  const Eigen::Vector3d v = aa.angle() * aa.axis();
  for (int i = 0; i < 3; ++i) {
    b[static_cast<std::size_t>(i)] = v[i];
    b[static_cast<std::size_t>(3 + i)] = T.translation()[i];
  }
  return b;
}
Eigen::Isometry3d FromBlocks(const PoseBlocks& b) {
  const Eigen::Vector3d v(b[0], b[1], b[2]);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (v.norm() > 0) T.linear() = Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(b[3], b[4], b[5]);
  return T;
}

// The parameter blocks of a problem, filled from and returned to RigProblem.
struct Blocks {
  std::vector<std::array<double, 4>> k, d;
  std::vector<PoseBlocks> frames, extrinsics;

  explicit Blocks(const RigProblem& p) {
    for (const CameraParams& c : p.cameras) {
      k.push_back(c.k);
      d.push_back(c.d);
    }
    for (const Eigen::Isometry3d& T : p.T_C0_T) frames.push_back(ToBlocks(T));
    for (const Eigen::Isometry3d& T : p.T_C0_C) extrinsics.push_back(ToBlocks(T));
  }
  void WriteTo(RigProblem& p) const {
    for (std::size_t c = 0; c < p.cameras.size(); ++c) {
      p.cameras[c].k = k[c];
      p.cameras[c].d = d[c];
      p.T_C0_C[c] = FromBlocks(extrinsics[c]);
    }
    for (std::size_t f = 0; f < p.T_C0_T.size(); ++f) p.T_C0_T[f] = FromBlocks(frames[f]);
  }
};

// Residuals of every observation at the problem's parameters, no loss.
std::vector<Eigen::Vector2d> Residuals(const Target& target, const RigProblem& p) {
  Blocks b(p);
  std::vector<Eigen::Vector2d> r;
  r.reserve(p.observations.size());
  for (const Observation& o : p.observations) {
    const auto c = static_cast<std::size_t>(o.camera);
    const auto f = static_cast<std::size_t>(o.frame);
    const ReprojectionError e{p.cameras[c].model, target.Point(o.corner_id), o.uv};
    Eigen::Vector2d ri(1e9, 1e9);
    const double* aa_T = b.frames[f].data();
    if (c == 0) e(b.k[c].data(), b.d[c].data(), aa_T, aa_T + 3, ri.data());
    else e(b.k[c].data(), b.d[c].data(), aa_T, aa_T + 3, b.extrinsics[c].data(), b.extrinsics[c].data() + 3, ri.data());
    r.push_back(ri);
  }
  return r;
}

double Rms(const std::vector<Eigen::Vector2d>& r, const std::vector<bool>& use) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < r.size(); ++i)
    if (use[i]) {
      sum += r[i].squaredNorm();
      ++n;
    }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

// One Ceres solve of the observations marked in `use`; the blocks in place.
ceres::Solver::Summary Solve(const Target& target, const RigProblem& p, const std::vector<bool>& use, Blocks& b,
                             const SolveParams& params, ceres::Problem& problem) {
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    if (!use[i]) continue;
    const Observation& o = p.observations[i];
    const auto c = static_cast<std::size_t>(o.camera);
    const auto f = static_cast<std::size_t>(o.frame);
    auto* e = new ReprojectionError{p.cameras[c].model, target.Point(o.corner_id), o.uv};
    double* aa_T = b.frames[f].data();
    if (c == 0) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReprojectionError, 2, 4, 4, 3, 3>(e),
                               new ceres::HuberLoss(params.huber_px), b.k[c].data(), b.d[c].data(), aa_T, aa_T + 3);
    } else {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReprojectionError, 2, 4, 4, 3, 3, 3, 3>(e),
                               new ceres::HuberLoss(params.huber_px), b.k[c].data(), b.d[c].data(), aa_T, aa_T + 3,
                               b.extrinsics[c].data(), b.extrinsics[c].data() + 3);
    }
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_SCHUR;  // the frames' poses eliminated first
  options.max_num_iterations = params.max_iterations;
  options.function_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return summary;
}

// The solution's 1σ: the covariance of the cameras' blocks and of the
// extrinsics (camera 0's is no block of the problem: the identity), scaled
// by the residual variance s² = Σ|r|²/(2·corners − parameters).
void AddUncertainty(const RigProblem& p, const std::vector<bool>& use, Blocks& b, ceres::Problem& problem,
                    RigSolution& s) {
  const std::size_t cameras = p.cameras.size();
  std::size_t used = 0;
  for (bool u : use) used += u ? 1 : 0;
  const double parameters = 8.0 * cameras + 6.0 * (cameras - 1) + 6.0 * p.T_C0_T.size();
  const double dof = 2.0 * used - parameters;
  if (!(dof > 0)) throw ConfigError("too few corners: " + std::to_string(used) + " for " +
                                    std::to_string(static_cast<int>(parameters)) + " parameters");
  double sum = 0.0;
  for (std::size_t i = 0; i < use.size(); ++i)
    if (use[i]) sum += s.residual_px[i].squaredNorm();
  const double s2 = sum / dof;

  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  // null_space_rank 0 (the default): Compute() fails on a rank-deficient JᵀJ.
  options.min_reciprocal_condition_number = 1e-14;
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t c = 0; c < cameras; ++c) {
    pairs.emplace_back(b.k[c].data(), b.k[c].data());
    pairs.emplace_back(b.d[c].data(), b.d[c].data());
    if (c > 0) {
      pairs.emplace_back(b.extrinsics[c].data(), b.extrinsics[c].data());
      pairs.emplace_back(b.extrinsics[c].data() + 3, b.extrinsics[c].data() + 3);
      pairs.emplace_back(b.extrinsics[c].data(), b.extrinsics[c].data() + 3);
    }
  }
  if (!covariance.Compute(pairs, &problem))
    throw ConfigError("degenerate views: the parameters' covariance is rank deficient (tilt the target "
                      "more and cover the whole image)");
  for (std::size_t c = 0; c < cameras; ++c) {
    Eigen::Matrix4d Ck, Cd;
    covariance.GetCovarianceBlock(b.k[c].data(), b.k[c].data(), Ck.data());
    covariance.GetCovarianceBlock(b.d[c].data(), b.d[c].data(), Cd.data());
    std::array<double, 8> sigma{};
    for (int i = 0; i < 4; ++i) {
      sigma[static_cast<std::size_t>(i)] = std::sqrt(s2 * Ck(i, i));
      sigma[static_cast<std::size_t>(4 + i)] = std::sqrt(s2 * Cd(i, i));
    }
    s.sigma_camera.push_back(sigma);
    Eigen::Matrix<double, 6, 6> E = Eigen::Matrix<double, 6, 6>::Zero();
    if (c > 0) {
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> A, B, AB;
      covariance.GetCovarianceBlock(b.extrinsics[c].data(), b.extrinsics[c].data(), A.data());
      covariance.GetCovarianceBlock(b.extrinsics[c].data() + 3, b.extrinsics[c].data() + 3, B.data());
      covariance.GetCovarianceBlock(b.extrinsics[c].data(), b.extrinsics[c].data() + 3, AB.data());
      E.topLeftCorner<3, 3>() = A;
      E.bottomRightCorner<3, 3>() = B;
      E.topRightCorner<3, 3>() = AB;
      E.bottomLeftCorner<3, 3>() = AB.transpose();
      E *= s2;
    }
    s.covariance_T_C0_C.push_back(E);
  }
}

}  // namespace

double ReprojectionRms(const Target& target, const RigProblem& problem) {
  return Rms(Residuals(target, problem), std::vector<bool>(problem.observations.size(), true));
}

RigSolution SolveRig(const Target& target, const RigProblem& problem_in, const SolveParams& params) {
  if (problem_in.cameras.empty() || problem_in.T_C0_C.size() != problem_in.cameras.size() ||
      !problem_in.T_C0_C[0].isApprox(Eigen::Isometry3d::Identity()))
    throw std::logic_error("SolveRig: one T_C0_C per camera, the first the identity");
  RigProblem p = problem_in;
  const std::size_t n = p.observations.size();

  // First solve on everything, then again without the outliers it shows.
  std::vector<bool> use(n, true);
  int iterations = 0;
  {
    Blocks b(p);
    ceres::Problem problem;
    iterations += static_cast<int>(Solve(target, p, use, b, params, problem).iterations.size());
    b.WriteTo(p);
  }
  std::vector<Eigen::Vector2d> r = Residuals(target, p);
  const double first_rms = Rms(r, use);
  for (std::size_t i = 0; i < n; ++i) use[i] = r[i].norm() <= params.outlier_factor * first_rms;

  Blocks b(p);
  ceres::Problem problem;
  const ceres::Solver::Summary summary = Solve(target, p, use, b, params, problem);
  iterations += static_cast<int>(summary.iterations.size());
  b.WriteTo(p);

  RigSolution s;
  s.cameras = p.cameras;
  s.T_C0_C = p.T_C0_C;
  s.T_C0_T = p.T_C0_T;
  s.residual_px = Residuals(target, p);
  s.inlier = use;
  s.rms_px = Rms(s.residual_px, use);
  s.iterations = iterations;
  s.converged = summary.termination_type == ceres::CONVERGENCE;

  AddUncertainty(p, use, b, problem, s);
  return s;
}

Eigen::Isometry3d SolveTargetPose(const Target& target, const CameraParams& camera, const Detection& detection,
                                  double* rms_px, int* outliers, const SolveParams& params) {
  if (detection.size() < 4) throw std::invalid_argument("SolveTargetPose: fewer than 4 corners");
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (std::size_t i = 0; i < detection.size(); ++i) {
    const Eigen::Vector3d p = target.Point(detection.ids[i]);
    object.emplace_back(p.x(), p.y(), p.z());
    image.emplace_back(detection.uv[i].x(), detection.uv[i].y());
  }
  const cv::Matx33d K(camera.k[0], 0, camera.k[2], 0, camera.k[1], camera.k[3], 0, 0, 1);
  const cv::Vec4d d(camera.d[0], camera.d[1], camera.d[2], camera.d[3]);
  std::vector<cv::Point2d> normalised;
  if (camera.model == DistortionModel::kRadTan) cv::undistortPoints(image, normalised, K, d);
  else cv::fisheye::undistortPoints(image, normalised, K, d);
  cv::Mat rvec, tvec;
  cv::solvePnP(object, normalised, cv::Matx33d::eye(), cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE);
  double aa[3] = {rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2)};
  double p[3] = {tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)};

  // Solved twice, as SolveRig: all corners, then those within
  // outlier_factor × RMS (the RMS reported is theirs).
  std::array<double, 4> k = camera.k, dist = camera.d;
  std::vector<double> residual(detection.size());  // |r| of each corner at the pass's solution
  std::vector<bool> inlier(detection.size(), true);
  double rms = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    ceres::Problem problem;
    for (std::size_t i = 0; i < detection.size(); ++i)
      if (inlier[i])
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReprojectionError, 2, 4, 4, 3, 3>(
                                     new ReprojectionError{camera.model, target.Point(detection.ids[i]), detection.uv[i]}),
                                 new ceres::HuberLoss(params.huber_px), k.data(), dist.data(), aa, p);
    problem.SetParameterBlockConstant(k.data());
    problem.SetParameterBlockConstant(dist.data());
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = 50;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    double sum = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < detection.size(); ++i) {
      double r[2] = {0.0, 0.0};
      ReprojectionError{camera.model, target.Point(detection.ids[i]), detection.uv[i]}(k.data(), dist.data(), aa, p, r);
      residual[i] = std::hypot(r[0], r[1]);
      if (inlier[i]) sum += residual[i] * residual[i], ++n;
    }
    rms = std::sqrt(sum / std::max(n, 1));
    if (pass == 1) break;
    std::vector<bool> within(detection.size());
    for (std::size_t i = 0; i < detection.size(); ++i) within[i] = residual[i] <= params.outlier_factor * rms;
    if (std::count(within.begin(), within.end(), true) < 4) break;  // too few left: the first solve, all corners
    inlier = within;
  }
  if (rms_px) *rms_px = rms;
  if (outliers) *outliers = static_cast<int>(std::count(inlier.begin(), inlier.end(), false));
  const PoseBlocks b = {aa[0], aa[1], aa[2], p[0], p[1], p[2]};
  const Eigen::Isometry3d T_C_T = FromBlocks(b);
  return T_C_T;
}

}  // namespace murk::calibration
