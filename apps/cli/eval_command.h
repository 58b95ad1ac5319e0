// `murk eval --gt FILE --est FILE`: ATE and RPE of an estimated trajectory
// against ground truth (harness/trajectory_metrics.h: evo's definitions),
// on TUM or EuRoC ASL files (harness/trajectory_file.h).  Prints them;
// --json FILE writes
//   {"pairs", "max_diff_s", "alignment": {"method", "scale", "rotation", "translation"},
//    "ate": {"rmse", "mean", "median", "max", "min", "std"},
//    "rpe": {"delta", "delta_unit", "pairs", "trans_rmse", "trans_mean", "trans_median", "trans_max",
//            "rot_rmse_deg", "rot_mean_deg", "rot_median_deg", "rot_max_deg"}}
// and --plot FILE.png the top view of both trajectories, the ATE over time
// and the RPE's distribution (tools/eval_plot.py).
#pragma once

#include <string>

#include "harness/trajectory_metrics.h"

namespace murk::cli {

struct EvalOptions {
  std::string gt_file, est_file, json_file, plot_file;
  Alignment alignment{Alignment::kPosYaw};
  double delta{1.0};
  DeltaUnit delta_unit{DeltaUnit::kFrames};
  double max_diff_s{0.01};
};

/// Exit code 0; bad files → ConfigError; no pair within max_diff → ConfigError.
int Evaluate(const EvalOptions& options);

}  // namespace murk::cli
