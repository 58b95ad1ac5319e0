#include "controller/waypoint_trajectory.h"

namespace murk::controller {

WaypointTrajectory::WaypointTrajectory(const Eigen::Vector3d& start_W, const MissionParams& mission)
    : yaw_rad_(mission.yaw_rad) {
  std::vector<std::pair<Eigen::Vector3d, double>> points;  // (position, hold)
  if (mission.ground_idle_s > 0) points.emplace_back(start_W, mission.ground_idle_s);
  for (const auto& w : mission.waypoints) points.emplace_back(w.position_m, w.hold_s);
  if (mission.land) {
    const Eigen::Vector3d last = points.empty() ? start_W : points.back().first;
    points.emplace_back(Eigen::Vector3d(last.x(), last.y(), start_W.z()), 0.0);
  }
  Eigen::Vector3d from = start_W;
  double t = 0.0;
  for (const auto& [to, hold] : points) {
    const double move = 1.875 * (to - from).norm() / mission.cruise_speed_mps;
    segments_.push_back({from, to, t, move, hold});
    t += move + hold;
    from = to;
  }
  if (segments_.empty()) segments_.push_back({start_W, start_W, 0.0, 0.0, 0.0});
  duration_s_ = t;
}

TrajectoryPoint WaypointTrajectory::Sample(double t_s) const {
  const Segment* seg = &segments_.front();
  for (const auto& s : segments_)
    if (t_s >= s.t_start_s) seg = &s;
  TrajectoryPoint out;
  out.yaw_rad = yaw_rad_;
  const double local = t_s - seg->t_start_s;
  if (seg->move_s <= 0.0 || local >= seg->move_s) {
    out.p_W = seg->to;
    return out;
  }
  if (local <= 0.0) {
    out.p_W = seg->from;
    return out;
  }
  const double T = seg->move_s, u = local / T;
  const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  const double ds = 30.0 * u * u * (1.0 - 2.0 * u + u * u);
  const double dds = 60.0 * u * (1.0 + u * (-3.0 + 2.0 * u));
  const double ddds = 60.0 + u * (-360.0 + 360.0 * u);
  const Eigen::Vector3d d = seg->to - seg->from;
  out.p_W = seg->from + d * s;
  out.v_W = d * (ds / T);
  out.a_W = d * (dds / (T * T));
  out.j_W = d * (ddds / (T * T * T));
  return out;
}

}  // namespace murk::controller
