// A reference trajectory through waypoints: rest-to-rest minimum-jerk
// segments with holds, from the start position through the waypoints and,
// if the mission lands, down to the start height below the last waypoint.
//
// Segment k from p_a to p_b of length L and duration T = 1.875·L / v_cruise
// (so that the peak speed is v_cruise), with τ = t/T:
//   p(t) = p_a + (p_b − p_a)·s(τ),   s(τ) = 10τ³ − 15τ⁴ + 6τ⁵
// and v, a, j from s', s'', s''' divided by T, T², T³.  The heading
// turns from ψ_a to ψ_b (the mission's yaw_rad plus each waypoint's
// yaw_offset_rad, the short way round) by the same s(τ), and a segment that
// turns lasts at least T = 1.875·|ψ_b − ψ_a| / ω_cruise, so that its peak
// yaw rate is at most ω_cruise = cruise_yaw_rate_rad_s.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "controller/mission.h"
#include "controller/trajectory.h"

namespace murk::controller {

class WaypointTrajectory : public Trajectory {
 public:
  /// `start_W`: where B rests before take-off.
  WaypointTrajectory(const Eigen::Vector3d& start_W, const MissionParams& mission);

  /// The reference at t seconds after the start; holds the end point after the end.
  TrajectoryPoint Sample(double t_s) const override;
  double duration_s() const override { return duration_s_; }
  /// The final reference position.
  const Eigen::Vector3d& end_W() const { return segments_.back().to; }

 private:
  struct Segment {
    Eigen::Vector3d from, to;
    double yaw_from_rad, yaw_to_rad;
    double t_start_s, move_s, hold_s;
  };
  std::vector<Segment> segments_;
  double duration_s_{0.0};
};

}  // namespace murk::controller
