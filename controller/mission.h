// The `mission:` section of a scenario: what the vehicle is asked to fly.
//   type waypoints  through `waypoints` (minimum-jerk segments with holds)
//   type figure8    take off to `figure8.center_m`, fly the figure-8, land
//   type goal       take off to the goal's height, plan a collision-free path
//                   to `goal.position_m` (OMPL + minimum snap), fly it, land
// All positions are of B in W (m).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "controller/figure8_trajectory.h"
#include "models/params.h"

namespace murk::controller {

struct Waypoint {
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};  // of B, in W
  double hold_s{0.0};                                   // hover time on arrival
  double yaw_offset_rad{0.0};                           // heading on arrival: the mission's yaw_rad + this

  template <class V>
  void Visit(V& v) {
    v("position_m", position_m);
    v("hold_s", hold_s, NonNegative());
    v("yaw_offset_rad", yaw_offset_rad, InRange(-M_PI, M_PI));
  }
};

/// What a mission flies: its waypoints, a figure eight, or an OMPL plan to a goal.
enum class MissionType { kWaypoints, kFigure8, kGoal };

}  // namespace murk::controller

namespace murk {
template <>
struct EnumNames<controller::MissionType> {
  static constexpr std::pair<controller::MissionType, const char*> kNames[] = {
      {controller::MissionType::kWaypoints, "waypoints"},
      {controller::MissionType::kFigure8, "figure8"},
      {controller::MissionType::kGoal, "goal"}};
};
}  // namespace murk

namespace murk::controller {

struct MissionParams {
  MissionType type{MissionType::kWaypoints};
  double cruise_speed_mps{1.0};  // waypoints: peak speed; goal: speed limit
  double yaw_rad{0.0};           // heading (waypoints: each turns from it by its yaw_offset_rad)
  double cruise_yaw_rate_rad_s{0.5};  // waypoints: peak yaw rate of a segment that turns
  bool land{true};               // descend to the start height at the end
  double hold_s{2.0};            // figure8, goal: hover after take-off and before landing
  double ground_idle_s{0.0};     // rest on the ground, armed, before take-off (static start for an estimator)
  std::vector<Waypoint> waypoints;
  Figure8Params figure8;
  Waypoint goal;

  template <class V>
  void Visit(V& v) {
    v("type", type);
    v("cruise_speed_mps", cruise_speed_mps, InRange(0.05, 20.0));
    v("yaw_rad", yaw_rad, InRange(-M_PI, M_PI));
    v("cruise_yaw_rate_rad_s", cruise_yaw_rate_rad_s, InRange(0.05, 5.0));
    v("land", land);
    v("hold_s", hold_s, NonNegative());
    v("ground_idle_s", ground_idle_s, NonNegative());
    v("waypoints", waypoints);
    v("figure8", figure8);
    v("goal", goal);
  }
};

}  // namespace murk::controller
