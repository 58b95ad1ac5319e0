// How an estimated trajectory is scored against ground truth: the figures
// of metrics.json and of `murk eval`, defined as evo defines them
// (Grupp 2017, github.com/MichaelGrupp/evo), so that its users get the
// same numbers.
//
// Association (evo's associate_trajectories): each pose of the shorter
// trajectory is paired with the pose of the longer one nearest in time,
// and the pair kept when |Δt| ≤ max_diff.
//
// Alignment x ↦ s·R·x + t of the estimate onto the truth, over the paired
// positions p̂_k → p_k:
//   none    s = 1, R = I, t = 0;
//   posyaw  (OpenVINS' ov_eval) s = 1, R = R_z(ψ), with centred positions
//           a = p̂ − mean(p̂), b = p − mean(p):
//             ψ = atan2(Σ a_x·b_y − a_y·b_x, Σ a_x·b_x + a_y·b_y),
//             t = mean(p) − R_z(ψ)·mean(p̂);
//   se3     Umeyama (1991) without scale: R, t minimising Σ |R·p̂_k + t − p_k|²;
//   sim3    Umeyama with scale: s, R, t minimising Σ |s·R·p̂_k + t − p_k|².
// A pose's attitude is carried along: q ↦ R·q.
//
// ATE: the errors e_k = |s·R·p̂_k + t − p_k| and their statistics (RMSE,
// mean, median, max, min, std with evo's numpy conventions: the median of
// an even count the mean of the middle two, std over n).
//
// RPE (evo's defaults: pairs (i, j) taken on the aligned estimate): with
// Q the true and P the estimated poses, E = (Q_i⁻¹·Q_j)⁻¹·(P_i⁻¹·P_j);
// translation error |t(E)| and rotation error the angle of R(E), in
// degrees.  Pairs a delta apart: in frames, i = 0, D, 2D, … and j the next
// of them; in metres, the indices where the estimate's path, summed from
// the previous index (and from the first pose for the first one), first
// reaches D, each paired with the next.
//
// NEES of a position: eᵀ·Σ⁻¹·e, e = p̂ − p (3 for a consistent filter).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace murk {

struct StampedPose {
  double t_s{0.0};
  Eigen::Vector3d p{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond q{Eigen::Quaterniond::Identity()};
};
using Trajectory = std::vector<StampedPose>;

/// The paired poses: gt[k] and est[k] were associated.
struct PosePairs {
  Trajectory gt, est;
};

/// evo's association (above).  Both trajectories in time order.
PosePairs Associate(const Trajectory& gt, const Trajectory& est, double max_diff_s);

enum class Alignment { kNone, kPosYaw, kSe3, kSim3 };
/// "none", "posyaw", "se3", "sim3" → the alignment; anything else → nullopt.
std::optional<Alignment> ParseAlignment(const std::string& name);
/// The alignment's name, as ParseAlignment reads it.
const char* NameOf(Alignment alignment);

/// x ↦ s·R·x + t.
struct Similarity {
  double s{1.0};
  Eigen::Matrix3d R{Eigen::Matrix3d::Identity()};
  Eigen::Vector3d t{Eigen::Vector3d::Zero()};
  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const { return s * (R * p) + t; }
  StampedPose Apply(const StampedPose& pose) const;
};

/// The alignment of pairs.est onto pairs.gt (the identity for fewer than
/// three pairs, or for kNone).
Similarity Align(const PosePairs& pairs, Alignment alignment);

struct ErrorStatistics {
  int count{0};
  double rmse{0.0}, mean{0.0}, median{0.0}, max{0.0}, min{0.0}, std{0.0};
};
ErrorStatistics Statistics(const std::vector<double>& errors);

/// |S(p̂_k) − p_k| per pair.
std::vector<double> AbsolutePositionErrors(const PosePairs& pairs, const Similarity& S);

enum class DeltaUnit { kFrames, kMeters };
struct RelativeErrors {
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  std::vector<double> translation_m, rotation_deg;
};
/// RPE over `pairs` (the estimate already aligned), pairs `delta` apart.
RelativeErrors RelativePoseErrors(const PosePairs& pairs, double delta, DeltaUnit unit);

/// The run bundle's ATE: RMSE after posyaw alignment, pairs within 10 ms
/// (what `murk eval --align posyaw` gives on groundtruth.tum and estimate.tum).
double AbsoluteTrajectoryError(const Trajectory& gt, const Trajectory& est);


/// The position's NEES e^T P^-1 e, e = estimated - truth; NaN (not defined)
/// while the covariance is below (1 mm)^2 on some axis: then it is the gauge
/// of the take-off (the filter's world frame is its start pose, known
/// exactly), not an uncertainty, and a sub-millimetre settling on the ground
/// would count as thousands.
double PositionNees(const Eigen::Vector3d& estimated, const Eigen::Vector3d& truth, const Eigen::Matrix3d& covariance);

}  // namespace murk
