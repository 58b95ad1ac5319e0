// Runs a scenario to its end and writes the run bundle:
//   config.yaml      the effective configuration
//   groundtruth.csv  EuRoC ASL ground truth at every IMU tick
//   groundtruth.tum  TUM trajectory (t x y z qx qy qz qw)
//   imu.csv          EuRoC ASL IMU samples
//   control.csv      reference, state and command at every control tick
//   frames/          sample camera frames (output.frames_every_s)
//   video.mp4        visible | thermal side by side (output.video)
//   estimate.tum, estimator.csv, estimator.log   the filter (harness/estimator_run.h)
//   metrics.json     see RunMetrics
// The bundle is written into "<out>.partial-<pid>" and renamed to <out> only
// when complete, so a folder named <out> is always a whole run.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "harness/estimator_run.h"
#include "harness/scenario.h"

namespace murk {

/// Where the CPU time of a run went (s): each camera's render and image
/// formation (on the thread that did them), the filter, and the loop
/// (physics, IMU, control and the run's files on the stepping thread).
struct CpuShares {
  double visible_render_s{0.0};
  double visible_formation_s{0.0};
  double thermal_render_s{0.0};
  double thermal_formation_s{0.0};
  double estimator_s{0.0};
  double physics_control_s{0.0};

  double Cameras() const { return visible_render_s + visible_formation_s + thermal_render_s + thermal_formation_s; }
  double Total() const { return Cameras() + estimator_s + physics_control_s; }
  /// Each part per simulated second (CPU s per s, as metrics.json holds it).
  nlohmann::ordered_json PerSimSecond(double sim_s) const;
};

/// A safety monitor transition, as metrics.json lists it.
struct SafetyRecord {
  double time_s;
  std::string cause;
  std::string action;
};

struct RunMetrics {
  std::string status{"ok"};  // "ok", "emergency_landing" (the safety monitor landed) or the error that stopped the run
  double tracking_rmse_m{0.0};     // RMS |p_ref − p| over armed control ticks
  double max_tilt_deg{0.0};
  double final_tilt_deg{0.0};
  bool landed{false};              // touched down and disarmed at the mission's end
  double sim_duration_s{0.0};
  double wall_time_s{0.0};
  double real_time_factor{0.0};    // sim_duration_s / wall_time_s
  int visible_frames{0};           // camera frames formed
  int thermal_frames{0};
  int thermal_frozen_frames{0};    // repeated during flat-field corrections
  // MPC only (empty with the PID): CPU time of one update, 99th percentile,
  // and the CPU time per simulated second of flight; QP failures that fell
  // back to the LQR law.
  std::optional<double> mpc_ms_p99;
  std::optional<double> mpc_cpu_fraction;
  std::optional<int> mpc_fallbacks;
  // Worlds with obstacles: the smallest clearance while armed (m) and the
  // contacts begun with an obstacle.
  std::optional<double> min_clearance_m;
  int collisions{0};
  // Goal missions: see PlanSummary (harness/mission_planning.h).
  std::optional<double> plan_time_s;
  std::optional<double> plan_first_solution_s;
  std::optional<double> path_length_m;
  std::optional<double> grid_path_length_m;
  std::optional<double> path_length_ratio;
  // Scenarios with cameras and estimator.ekf.enabled: the filter's scores.
  std::optional<EstimatorMetrics> estimator;
  int threads{1};
  CpuShares cpu;
  // The largest distance of the true path (every 0.1 s) from the planned one, m.
  double max_excursion_m{0.0};
  // The safety monitor's transitions (closed loop).
  std::vector<SafetyRecord> safety_events;
};

/// Called now and then with the simulated time, the run's end (s) and the
/// estimate's latest position error (m; NaN without a filter).
using ProgressFn = std::function<void(double t_s, double end_s, double error_m)>;

/// Called with the finished (still partial) folder before it is renamed, to
/// add derived files such as plots and the report.
using FinishFn = std::function<void(const std::string& folder)>;

/// The largest distance of the `flown` points from the `plan`'s path (the
/// polyline of its samples every 10 ms), m.
double MaxExcursion(const controller::Trajectory& plan, const std::vector<Eigen::Vector3d>& flown);

/// Runs `scenario` into `out_dir`.  Throws ConfigError if `out_dir` exists or
/// the models do not load (nothing is left behind); a failure during the run
/// is reported in the returned metrics and the bundle is still written.
/// `threads` 1 runs everything on the caller's thread; more runs each camera
/// and the filter on threads of their own, with the same files as a result.
RunMetrics RunScenario(const Scenario& scenario, const std::string& out_dir,
                       const ProgressFn& progress = nullptr, const FinishFn& finish = nullptr,
                       int threads = 1);

}  // namespace murk
