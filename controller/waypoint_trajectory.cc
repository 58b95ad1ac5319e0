#include "controller/waypoint_trajectory.h"

#include <algorithm>
#include <cmath>

namespace murk::controller {

WaypointTrajectory::WaypointTrajectory(const Eigen::Vector3d& start_W, const MissionParams& mission) {
  struct Point {
    Eigen::Vector3d p_W;
    double yaw_rad, hold_s;
  };
  std::vector<Point> points;
  const double yaw0 = mission.yaw_rad;
  if (mission.ground_idle_s > 0) points.push_back({start_W, yaw0, mission.ground_idle_s});
  for (const auto& w : mission.waypoints) points.push_back({w.position_m, yaw0 + w.yaw_offset_rad, w.hold_s});
  if (mission.land) {
    const Point last = points.empty() ? Point{start_W, yaw0, 0.0} : points.back();
    points.push_back({Eigen::Vector3d(last.p_W.x(), last.p_W.y(), start_W.z()), last.yaw_rad, 0.0});
  }
  Eigen::Vector3d from = start_W;
  double yaw_from = yaw0, t = 0.0;
  for (const Point& to : points) {
    // The heading takes the short way round; a turn on the spot takes time too.
    const double yaw_to = yaw_from + std::remainder(to.yaw_rad - yaw_from, 2.0 * M_PI);
    const double move = std::max(1.875 * (to.p_W - from).norm() / mission.cruise_speed_mps,
                                 1.875 * std::abs(yaw_to - yaw_from) / mission.cruise_yaw_rate_rad_s);
    segments_.push_back({from, to.p_W, yaw_from, yaw_to, t, move, to.hold_s});
    t += move + to.hold_s;
    from = to.p_W;
    yaw_from = yaw_to;
  }
  if (segments_.empty()) segments_.push_back({start_W, start_W, yaw0, yaw0, 0.0, 0.0, 0.0});
  duration_s_ = t;
}

TrajectoryPoint WaypointTrajectory::Sample(double t_s) const {
  const Segment* seg = &segments_.front();
  for (const auto& s : segments_)
    if (t_s >= s.t_start_s) seg = &s;
  TrajectoryPoint out;
  const double local = t_s - seg->t_start_s;
  if (seg->move_s <= 0.0 || local >= seg->move_s) {
    out.p_W = seg->to;
    out.yaw_rad = std::remainder(seg->yaw_to_rad, 2.0 * M_PI);
    return out;
  }
  if (local <= 0.0) {
    out.p_W = seg->from;
    out.yaw_rad = std::remainder(seg->yaw_from_rad, 2.0 * M_PI);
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
  out.yaw_rad = std::remainder(seg->yaw_from_rad + (seg->yaw_to_rad - seg->yaw_from_rad) * s, 2.0 * M_PI);
  return out;
}

}  // namespace murk::controller
