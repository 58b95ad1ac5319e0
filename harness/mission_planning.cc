#include "harness/mission_planning.h"

#include <chrono>

#include "controller/min_snap_trajectory.h"
#include "controller/path_planner.h"
#include "controller/waypoint_trajectory.h"
#include "sim/occupancy_builder.h"

namespace murk {

PlannedMission PlanGoalMission(const Scenario& scenario, const sim::World& world,
                               const Eigen::Vector3d& rest_W) {
  const auto t0 = std::chrono::steady_clock::now();
  const ScenarioParams& p = scenario.params;
  const controller::MissionParams& mission = p.mission;
  const Eigen::Vector3d goal = mission.goal.position_m;
  const Eigen::Vector3d start(rest_W.x(), rest_W.y(), goal.z());

  const sim::ObstacleField obstacles(world);
  const OccupancyGrid grid = sim::BuildOccupancyGrid(obstacles, p.planning.grid);
  const controller::PlannedPath path = controller::PlanPath(
      grid, start, goal, p.planning.planner, static_cast<std::uint32_t>(p.seed));
  int insertions = 0;
  auto flight = std::make_unique<controller::MinSnapTrajectory>(controller::CollisionFreeMinSnap(
      grid, path.waypoints, mission.cruise_speed_mps, p.planning.trajectory, scenario.vehicle,
      mission.yaw_rad, &insertions));

  PlannedMission out;
  PlanSummary& s = out.summary;
  s.first_solution_s = path.first_solution_s;
  s.path_length_m = controller::PathLength(*flight, 0.0, flight->duration_s());
  s.grid_path_length_m = path.grid_path_length_m;
  s.path_length_ratio = s.grid_path_length_m > 0 ? s.path_length_m / s.grid_path_length_m : 0.0;
  s.waypoints = static_cast<int>(flight->waypoints().size());
  s.midpoint_insertions = insertions;

  // Take off above the start, hold, fly, hold, land below the goal.
  controller::MissionParams up = mission;
  up.land = false;
  up.waypoints = {{start, mission.hold_s}};
  controller::MissionParams down = mission;
  down.land = false;
  down.waypoints = {{goal, mission.hold_s}};
  if (mission.land) down.waypoints.push_back({Eigen::Vector3d(goal.x(), goal.y(), rest_W.z()), 0.0});
  auto sequence = std::make_unique<controller::TrajectorySequence>();
  sequence->Append(std::make_unique<controller::WaypointTrajectory>(rest_W, up));
  s.trajectory_start_s = sequence->duration_s();
  s.trajectory_end_s = s.trajectory_start_s + flight->duration_s();
  sequence->Append(std::move(flight));
  sequence->Append(std::make_unique<controller::WaypointTrajectory>(goal, down));
  out.reference = std::move(sequence);
  s.plan_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace murk
