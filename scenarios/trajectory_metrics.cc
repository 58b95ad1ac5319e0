#include "scenarios/trajectory_metrics.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace murk {

Eigen::Vector3d PosYawAlignment::Apply(const Eigen::Vector3d& p) const {
  return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) * p + t;
}

PosYawAlignment AlignPosYaw(const std::vector<Eigen::Vector3d>& estimated, const std::vector<Eigen::Vector3d>& truth) {
  PosYawAlignment a;
  if (estimated.empty() || estimated.size() != truth.size()) return a;
  Eigen::Vector3d me = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < estimated.size(); ++k) {
    me += estimated[k];
    mt += truth[k];
  }
  me /= static_cast<double>(estimated.size());
  mt /= static_cast<double>(truth.size());
  double cross = 0.0, dot = 0.0;
  for (std::size_t k = 0; k < estimated.size(); ++k) {
    const Eigen::Vector3d e = estimated[k] - me, t = truth[k] - mt;
    cross += e.x() * t.y() - e.y() * t.x();
    dot += e.x() * t.x() + e.y() * t.y();
  }
  a.yaw_rad = (cross == 0.0 && dot == 0.0) ? 0.0 : std::atan2(cross, dot);
  a.t = mt - Eigen::AngleAxisd(a.yaw_rad, Eigen::Vector3d::UnitZ()) * me;
  return a;
}

double AbsoluteTrajectoryError(const std::vector<Eigen::Vector3d>& estimated, const std::vector<Eigen::Vector3d>& truth) {
  if (estimated.empty() || estimated.size() != truth.size()) return 0.0;
  const PosYawAlignment a = AlignPosYaw(estimated, truth);
  double sum = 0.0;
  for (std::size_t k = 0; k < estimated.size(); ++k) sum += (a.Apply(estimated[k]) - truth[k]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(estimated.size()));
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const std::size_t rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  const std::size_t i = std::min(values.size() - 1, rank > 0 ? rank - 1 : 0);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(i), values.end());
  return values[i];
}

double PositionNees(const Eigen::Vector3d& estimated, const Eigen::Vector3d& truth, const Eigen::Matrix3d& covariance) {
  const Eigen::Vector3d e = estimated - truth;
  return e.dot(covariance.ldlt().solve(e));
}

}  // namespace murk
