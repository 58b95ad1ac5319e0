// One scenario over several seeds.  A seed draws every random source of a
// run (IMU biases and noise, dust, fog, the thermal fixed pattern), so one
// flight is one draw: a filter's consistency, or what a parameter does to
// the drift, is judged over seeds (`murk run SCENARIO --seeds 1-5`).
//   <out>/seed-<S>/   each run's bundle (harness/runner.h)
//   <out>/seeds.json  per seed its status and the filter's scores (as in its
//                     metrics.json), and over the seeds the summary below
// The batch is written into "<out>.partial-<pid>" and renamed to <out> when
// every run has ended, as a single run is.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "harness/runner.h"

namespace murk {

/// "1-5" or "1,3,7" (ascending ranges, no repeats) → the seeds; anything
/// else → ConfigError naming `--seeds`.
std::vector<std::uint64_t> ParseSeedList(const std::string& text);

struct SeedRun {
  std::uint64_t seed{0};
  RunMetrics metrics;
};

/// Over the runs whose status is "ok" and that ran the filter.
struct SeedSummary {
  int runs{0};
  int failed_runs{0};    // status other than "ok"
  int diverged_runs{0};  // the filter diverged (and reset) at least once
  std::optional<double> drift_percent_median;  // nearest rank
  std::optional<double> drift_percent_max;
  std::optional<double> ate_rmse_m_median;
  // ANEES: the mean over the runs of each run's time-mean position NEES
  // (Bar-Shalom, Li & Kirubarajan 2001, §5.4); 3 for a consistent filter.
  std::optional<double> nees_position_average;

  nlohmann::ordered_json ToJson() const;
};

SeedSummary SummarizeSeeds(const std::vector<SeedRun>& runs);

/// Loads `scenario_file` with `overrides` plus seed=S for every seed first
/// (a bad file or override fails before anything is run or written), then
/// runs them one after the other.  Throws ConfigError if `out_dir` exists.
/// `progress` gets the seed's index with the run's times; `threads` as for
/// RunScenario.
std::vector<SeedRun> RunSeeds(const std::string& scenario_file, const std::vector<std::string>& overrides,
                              const std::vector<std::uint64_t>& seeds, const std::string& out_dir,
                              const std::function<void(std::size_t, double, double, double)>& progress = nullptr,
                              const FinishFn& finish = nullptr, int threads = 1);

}  // namespace murk
