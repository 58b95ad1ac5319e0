// How an estimated trajectory is scored against ground truth (the figures
// of metrics.json), following the conventions of OpenVINS' ov_eval:
//   posyaw alignment: the yaw ψ and translation t minimising
//     Σ_k |R_z(ψ)·p̂_k + t − p_k|²,
//   closed form with centred positions a = p̂ − mean(p̂), b = p − mean(p):
//     ψ = atan2(Σ a_x·b_y − a_y·b_x, Σ a_x·b_x + a_y·b_y),  t = mean(p) − R_z(ψ)·mean(p̂);
//   ATE = √(mean_k |R_z(ψ)·p̂_k + t − p_k|²);
//   NEES of a position: eᵀ·Σ⁻¹·e, e = p̂ − p (3 for a consistent filter).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace murk {

struct PosYawAlignment {
  double yaw_rad{0.0};
  Eigen::Vector3d t{Eigen::Vector3d::Zero()};
  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const;
};

/// The alignment of `estimated` onto `truth` (same length, paired by index).
PosYawAlignment AlignPosYaw(const std::vector<Eigen::Vector3d>& estimated, const std::vector<Eigen::Vector3d>& truth);

/// RMS position error after posyaw alignment.
double AbsoluteTrajectoryError(const std::vector<Eigen::Vector3d>& estimated, const std::vector<Eigen::Vector3d>& truth);

/// The q-quantile (0..1) of `values` by the nearest-rank rule (0 if empty).
double Quantile(std::vector<double> values, double q);

double PositionNees(const Eigen::Vector3d& estimated, const Eigen::Vector3d& truth, const Eigen::Matrix3d& covariance);

}  // namespace murk
