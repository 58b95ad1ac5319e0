// `murk bench` targets.  Each prints a table for people and, given a JSON
// path, writes the same figures as one JSON object.  Timings come from
// Google Benchmark; figures are ratios or per-step costs, never pass/fail.
#pragma once

#include <string>

namespace murk::cli {

/// Physics + IMU + control of `scenario_file` without cameras, one core.
/// Figures: real_time_factor (simulated s per CPU s), us_per_physics_step.
int BenchPhysics(const std::string& scenario_file, const std::string& json_file);

/// Per camera: ms per frame of murk's full image formation (render included)
/// and of a bare MuJoCo render of the same view, their ratio (the larger
/// of the two cameras' as overhead_ratio), the formation alone on a fixed
/// render (<camera>_formation_ms and its ratio to the bare render), one
/// 20 ms dust step, and the real-time factor of the scenario with both
/// cameras at their rates on `threads` threads (frames left to the lanes).
int BenchRender(const std::string& scenario_file, const std::string& json_file, int threads);

/// The whole scenario flown as `murk run` flies it (physics, both cameras,
/// obscurants, mask, filter, controller, the run's files) on `threads`
/// threads, into a scratch folder removed afterwards.  Figures:
/// real_time_factor (simulated s per wall s) and, per part, its CPU s per
/// simulated s (cpu_<part>) and its share of all the CPU (share_<part>).
int BenchLoop(const std::string& scenario_file, const std::string& json_file, int threads);
/// The linear MPC's update (figure-8 reference) and the planner's time to a
/// first solution in `scenario_file`'s world (a goal mission).  Figures:
/// mpc_ms_median, mpc_ms_p99, mpc_cpu_fraction (at control.rate_hz),
/// plan_first_solution_s.
int BenchControl(const std::string& scenario_file, const std::string& json_file);

/// The entropy mask and the corner candidates on a 640 × 512 thermal frame
/// of the scenario, median per frame, against OpenCV's FAST alone on the
/// same frame: mask_ms, mask_and_corners_ms, fast_ms and their ratios.
int BenchMask(const std::string& scenario_file, const std::string& json_file);

/// Camera calibration on a dataset of target images (murk calibrate
/// intrinsics, radtan): the AprilGrid or checkerboard detection per image
/// (median over the images; the images decoded beforehand), OpenCV's
/// calibrateCamera (the start) and murk's Ceres solve with its covariance
/// on all the views.  Figures: detect_ms_per_image, opencv_start_s,
/// ceres_solve_s, views, corners, and calibrate_s (what one calibration
/// of the dataset costs: detection of every image + start + solve).
int BenchCalibrate(const std::string& dataset, const std::string& camera, const std::string& target_file,
                   const std::string& json_file);

/// Two benchmarks' JSON files side by side (`murk bench … --json`): per
/// figure both values and new/old.  For the CPU figures (cpu_*, share_*,
/// *_ms, *_s) a ratio above `slower` is marked "slower", below 1/`slower`
/// "faster"; for rates (real_time_factor, *_per_s) the other way round.
/// Prints only: timing never fails (0); a file that is missing, not a JSON
/// object of numbers, or shares no figure with the other is ConfigError.
int BenchCompare(const std::string& old_file, const std::string& new_file, double slower = 1.2);

}  // namespace murk::cli
