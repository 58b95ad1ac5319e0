// A goal mission (mission.type: goal): from the world's obstacles to a
// reference trajectory.
//
//   obstacles of the scene (sim/occupancy_builder.h)
//   → inflated occupancy grid (planning.grid)
//   → A* reachability and shortest grid path, RRT-Connect, Informed RRT* or
//     BIT*, simplification (controller/path_planner.h, planning.planner)
//   → minimum-snap trajectory within mission.cruise_speed_mps and
//     planning.trajectory's limits, collision-checked with midpoint
//     insertion (controller/min_snap_trajectory.h)
//   → take-off to the goal's height above the start, hold, the trajectory,
//     hold, landing below the goal.
#pragma once

#include <memory>

#include "controller/trajectory.h"
#include "harness/scenario.h"
#include "sim/world.h"

namespace murk {

/// What the planning did (metrics.json).
struct PlanSummary {
  double plan_time_s{0.0};          // grid + A* + search + simplification + trajectory
  double first_solution_s{0.0};     // RRT-Connect
  double path_length_m{0.0};        // of the minimum-snap trajectory
  double grid_path_length_m{0.0};   // A* on the same grid, pulled taut
  double path_length_ratio{0.0};    // path_length_m / grid_path_length_m
  int waypoints{0};                 // of the trajectory, after midpoint insertion
  int midpoint_insertions{0};
  double trajectory_start_s{0.0};   // when the planned part starts in the mission
  double trajectory_end_s{0.0};
};

struct PlannedMission {
  std::unique_ptr<controller::Trajectory> reference;
  PlanSummary summary;
};

/// Plans the scenario's goal mission in `world`, B resting at `rest_W`.
/// No path → controller::PlanningError (a ConfigError) naming start, goal and reason.
PlannedMission PlanGoalMission(const Scenario& scenario, const sim::World& world,
                               const Eigen::Vector3d& rest_W);

}  // namespace murk
