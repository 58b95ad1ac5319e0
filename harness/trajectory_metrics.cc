#include "harness/trajectory_metrics.h"
#include "models/geometry.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace murk {

PosePairs Associate(const Trajectory& gt, const Trajectory& est, double max_diff_s) {
  PosePairs out;
  const bool est_longer = est.size() > gt.size();
  const Trajectory& shorter = est_longer ? gt : est;
  const Trajectory& longer = est_longer ? est : gt;
  std::size_t j = 0;  // both in time order: the nearest stamp only moves forward
  for (const StampedPose& a : shorter) {
    if (longer.empty()) break;
    while (j + 1 < longer.size() && std::abs(longer[j + 1].t_s - a.t_s) < std::abs(longer[j].t_s - a.t_s)) ++j;
    if (std::abs(longer[j].t_s - a.t_s) > max_diff_s) continue;
    out.gt.push_back(est_longer ? a : longer[j]);
    out.est.push_back(est_longer ? longer[j] : a);
  }
  return out;
}

namespace {
constexpr std::pair<Alignment, const char*> kAlignmentNames[] = {
    {Alignment::kNone, "none"}, {Alignment::kPosYaw, "posyaw"}, {Alignment::kSe3, "se3"}, {Alignment::kSim3, "sim3"}};
}  // namespace

std::optional<Alignment> ParseAlignment(const std::string& name) {
  for (const auto& [a, n] : kAlignmentNames)
    if (name == n) return a;
  return std::nullopt;
}

const char* NameOf(Alignment alignment) {
  for (const auto& [a, n] : kAlignmentNames)
    if (a == alignment) return n;
  return "?";
}

StampedPose Similarity::Apply(const StampedPose& pose) const {
  StampedPose out = pose;
  out.p = Apply(pose.p);
  out.q = Eigen::Quaterniond(R * pose.q.toRotationMatrix());
  return out;
}

namespace {

Similarity AlignPosYaw(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& gt) {
  const Eigen::Vector3d me = est.rowwise().mean(), mt = gt.rowwise().mean();
  const Eigen::Matrix3Xd a = est.colwise() - me, b = gt.colwise() - mt;
  const double cross = (a.row(0).cwiseProduct(b.row(1)) - a.row(1).cwiseProduct(b.row(0))).sum();
  const double dot = (a.row(0).cwiseProduct(b.row(0)) + a.row(1).cwiseProduct(b.row(1))).sum();
  Similarity S;
  const double yaw = (cross == 0.0 && dot == 0.0) ? 0.0 : std::atan2(cross, dot);
  S.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  S.t = mt - S.R * me;
  return S;
}

}  // namespace

Similarity Align(const PosePairs& pairs, Alignment alignment) {
  const std::size_t n = pairs.est.size();
  if (alignment == Alignment::kNone || n < 3) return {};
  Eigen::Matrix3Xd est(3, n), gt(3, n);
  for (std::size_t k = 0; k < n; ++k) {
    est.col(static_cast<Eigen::Index>(k)) = pairs.est[k].p;
    gt.col(static_cast<Eigen::Index>(k)) = pairs.gt[k].p;
  }
  if (alignment == Alignment::kPosYaw) return AlignPosYaw(est, gt);
  // Eigen's implementation of Umeyama's closed form.
  const Eigen::Matrix4d T = Eigen::umeyama(est, gt, alignment == Alignment::kSim3);
  Similarity S;
  const Eigen::Matrix3d sR = T.topLeftCorner<3, 3>();
  S.s = std::cbrt(sR.determinant());
  S.R = sR / S.s;
  S.t = T.topRightCorner<3, 1>();
  return S;
}

ErrorStatistics Statistics(const std::vector<double>& errors) {
  ErrorStatistics s;
  s.count = static_cast<int>(errors.size());
  if (errors.empty()) return s;
  const double n = static_cast<double>(errors.size());
  double sum = 0.0, sum_sq = 0.0;
  for (double e : errors) {
    sum += e;
    sum_sq += e * e;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(sum_sq / n);
  double var = 0.0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t m = sorted.size() / 2;
  s.median = sorted.size() % 2 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  s.min = sorted.front();
  s.max = sorted.back();
  return s;
}

std::vector<double> AbsolutePositionErrors(const PosePairs& pairs, const Similarity& S) {
  std::vector<double> e;
  e.reserve(pairs.est.size());
  for (std::size_t k = 0; k < pairs.est.size(); ++k) e.push_back((S.Apply(pairs.est[k].p) - pairs.gt[k].p).norm());
  return e;
}

RelativeErrors RelativePoseErrors(const PosePairs& pairs, double delta, DeltaUnit unit) {
  RelativeErrors r;
  const Trajectory& est = pairs.est;
  std::vector<std::size_t> ids;
  if (unit == DeltaUnit::kFrames) {
    const std::size_t step = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(delta)));
    for (std::size_t i = 0; i < est.size(); i += step) ids.push_back(i);
  } else {
    double path = 0.0;
    for (std::size_t i = 0; i < est.size(); ++i) {
      if (i > 0) path += (est[i].p - est[i - 1].p).norm();
      if (path >= delta) {
        ids.push_back(i);
        path = 0.0;
      }
    }
  }
  auto pose = [](const StampedPose& s) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = s.q.normalized().toRotationMatrix();
    T.translation() = s.p;
    return T;
  };
  for (std::size_t k = 0; k + 1 < ids.size(); ++k) {
    const std::size_t i = ids[k], j = ids[k + 1];
    const Eigen::Isometry3d Q = pose(pairs.gt[i]).inverse() * pose(pairs.gt[j]);
    const Eigen::Isometry3d P = pose(est[i]).inverse() * pose(est[j]);
    const Eigen::Isometry3d E = Q.inverse() * P;
    r.pairs.emplace_back(i, j);
    r.translation_m.push_back(E.translation().norm());
    r.rotation_deg.push_back(Degrees(Eigen::AngleAxisd(E.linear()).angle()));
  }
  return r;
}

double AbsoluteTrajectoryError(const Trajectory& gt, const Trajectory& est) {
  const PosePairs pairs = Associate(gt, est, 0.01);
  return Statistics(AbsolutePositionErrors(pairs, Align(pairs, Alignment::kPosYaw))).rmse;
}

double PositionNees(const Eigen::Vector3d& estimated, const Eigen::Vector3d& truth, const Eigen::Matrix3d& covariance) {
  constexpr double kGaugeVariance_m2 = 1e-6;
  if (!(covariance.diagonal().minCoeff() >= kGaugeVariance_m2)) return NAN;
  const Eigen::Vector3d e = estimated - truth;
  return e.dot(covariance.ldlt().solve(e));
}

}  // namespace murk
