// `murk replay`: the filter on recorded sensor data (a drivers::SensorSource),
// the same filter and parameters as in a simulated flight.  Writes a run
// folder (refused if it exists; written into "<out>.partial-<pid>" and
// renamed when complete):
//   config.yaml    the effective estimator parameters
//   estimate.tum   the filter's estimate at every IMU sample once initialised
//   estimator.csv  a row per processed image (error and NEES against the
//                  ground truth, when the dataset has it)
//   estimator.log  the filter's events;  tracks.csv  track lengths
//   metrics.json   source, start_stamp_ns, status (ok, not_initialized),
//                  cameras (where each came from), ground_truth (whether
//                  the data had it), and the estimator's keys, the same as
//                  a flight's (harness/estimator_score.h; those against
//                  the simulator's own calibration and points are null)
// With ground truth, data from before the truth begins is skipped and the
// world frame is the truth's: the filter starts at the truth's position and
// yaw at the first replayed message (its tilt comes from the accelerometer,
// as on the ground in flight).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivers/sensor_source.h"
#include "estimator/estimator_params.h"

namespace murk {

struct ReplayParams {
  estimator::EstimatorParams estimator;

  template <class V>
  void Visit(V& v) {
    v("estimator", estimator);
  }
};

/// The filter settings a recording carries: estimator.yaml in the dataset
/// folder (or beside the bag), as `murk run --record` writes it; "" when
/// there is none.
std::string RecordedSettingsFile(const std::string& dataset_path);

/// The parameters from `settings_file` (a ReplayParams YAML; "" for the
/// scenarios' defaults with the zero-velocity update on:
/// estimator/zero_velocity.h) and then `--set` assignments (estimator.… keys); a bad key or
/// value → ConfigError naming the file and line, or `--set`.
ReplayParams LoadReplayParams(const std::string& settings_file, const std::vector<std::string>& overrides);

/// Replays `dataset` through the filter into `out_dir`; returns metrics.json.
/// Throws ConfigError if `out_dir` exists, or on a bad image on the way
/// (nothing is left behind).
nlohmann::ordered_json RunReplay(drivers::SensorSource& dataset, const std::string& source,
                                 const ReplayParams& params, const std::string& out_dir);

}  // namespace murk
