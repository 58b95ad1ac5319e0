// Trajectory files, as evo and the EuRoC/TUM benchmarks write them.
//   TUM:       "t tx ty tz qx qy qz qw" per line, t in seconds, spaces,
//              '#' comments (estimate.tum, groundtruth.tum);
//   EuRoC ASL: "t,px,py,pz,qw,qx,qy,qz[,…]" per line, t in nanoseconds,
//              commas, '#' header (state_groundtruth_estimate0/data.csv,
//              groundtruth.csv, and estimators' EuRoC-format output).
// The format is told by the first data line: commas make it EuRoC.
#pragma once

#include <string>

#include "harness/trajectory_metrics.h"

namespace murk {

/// Reads a trajectory file; a missing file, a short or non-numeric line,
/// a zero quaternion or a stamp that does not increase → ConfigError
/// "FILE:LINE: what".  An empty file is an error too.
Trajectory ReadTrajectory(const std::string& path);

}  // namespace murk
