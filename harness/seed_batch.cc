#include "harness/seed_batch.h"

#include <algorithm>
#include <filesystem>

#include "harness/trajectory_metrics.h"
#include "models/quantile.h"

namespace murk {
namespace fs = std::filesystem;
namespace {

std::uint64_t ParseSeed(const std::string& token, const std::string& text) {
  const bool digits = !token.empty() && token.size() <= 19 &&
                      std::all_of(token.begin(), token.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits) throw ConfigError("--seeds " + text + ": '" + token + "' is not a seed (a whole number)");
  return std::stoull(token);
}

}  // namespace

std::vector<std::uint64_t> ParseSeedList(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    const std::size_t dash = item.find('-');
    if (dash == std::string::npos) {
      seeds.push_back(ParseSeed(item, text));
    } else {
      const std::uint64_t first = ParseSeed(item.substr(0, dash), text);
      const std::uint64_t last = ParseSeed(item.substr(dash + 1), text);
      if (last < first) throw ConfigError("--seeds " + text + ": the range " + item + " runs backwards");
      if (last - first >= 1000) throw ConfigError("--seeds " + text + ": the range " + item + " holds over 1000 seeds");
      for (std::uint64_t s = first; s <= last; ++s) seeds.push_back(s);
    }
    start = comma + 1;
  }
  std::vector<std::uint64_t> sorted = seeds;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    throw ConfigError("--seeds " + text + ": a seed is listed twice");
  return seeds;
}

nlohmann::ordered_json SeedSummary::ToJson() const {
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(); };
  return {{"runs", runs},
          {"failed_runs", failed_runs},
          {"diverged_runs", diverged_runs},
          {"drift_percent_median", opt(drift_percent_median)},
          {"drift_percent_max", opt(drift_percent_max)},
          {"ate_rmse_m_median", opt(ate_rmse_m_median)},
          {"nees_position_average", opt(nees_position_average)}};
}

SeedSummary SummarizeSeeds(const std::vector<SeedRun>& runs) {
  SeedSummary s;
  s.runs = static_cast<int>(runs.size());
  std::vector<double> drift, ate, nees;
  for (const SeedRun& r : runs) {
    if (r.metrics.status != "ok") {
      ++s.failed_runs;
      continue;
    }
    if (!r.metrics.estimator) continue;
    const EstimatorMetrics& e = *r.metrics.estimator;
    if (e.diverged) ++s.diverged_runs;
    // A run without the figure (null in its metrics.json) is left out.
    if (e.drift_percent) drift.push_back(*e.drift_percent);
    if (e.ate_rmse_m) ate.push_back(*e.ate_rmse_m);
    if (e.nees_position_mean) nees.push_back(*e.nees_position_mean);
  }
  if (!drift.empty()) {
    s.drift_percent_median = Quantile(drift, 0.5);
    s.drift_percent_max = *std::max_element(drift.begin(), drift.end());
  }
  if (!ate.empty()) s.ate_rmse_m_median = Quantile(ate, 0.5);
  if (!nees.empty()) {
    double sum = 0.0;
    for (double v : nees) sum += v;
    s.nees_position_average = sum / static_cast<double>(nees.size());
  }
  return s;
}

std::vector<SeedRun> RunSeeds(const std::string& scenario_file, const std::vector<std::string>& overrides,
                              const std::vector<std::uint64_t>& seeds, const std::string& out_dir,
                              const std::function<void(std::size_t, double, double, double)>& progress,
                              const FinishFn& finish, int threads) {
  if (seeds.empty()) throw ConfigError("--seeds: no seed to run");
  StagedFolder::RefuseExisting(out_dir, "--out");  // before the models load
  std::vector<Scenario> scenarios;
  for (const std::uint64_t seed : seeds) {
    std::vector<std::string> o = overrides;
    o.push_back("seed=" + std::to_string(seed));
    scenarios.push_back(LoadScenario(scenario_file, o));
  }
  StagedFolder folder(out_dir, "--out");
  const fs::path& partial = folder.dir();
  std::vector<SeedRun> runs;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const ProgressFn one = progress ? ProgressFn([&, i](double t, double end, double error_m) { progress(i, t, end, error_m); }) : nullptr;
    runs.push_back({seeds[i], RunScenario(scenarios[i], (partial / ("seed-" + std::to_string(seeds[i]))).string(),
                                          one, finish, threads)});
  }
  nlohmann::ordered_json j;
  j["scenario"] = scenarios.front().params.name;
  j["seeds"] = nlohmann::ordered_json::array();
  for (const SeedRun& r : runs) {
    nlohmann::ordered_json row = {{"seed", r.seed}, {"status", r.metrics.status}};
    if (r.metrics.estimator) row.update(r.metrics.estimator->ToJson());  // as in its metrics.json
    j["seeds"].push_back(row);
  }
  j["summary"] = SummarizeSeeds(runs).ToJson();
  WriteText(partial / "seeds.json", j.dump(2) + "\n");
  folder.Commit();
  return runs;
}

}  // namespace murk
