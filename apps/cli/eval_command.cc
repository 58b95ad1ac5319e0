#include "apps/cli/eval_command.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "models/params.h"
#include "harness/estimator_files.h"
#include "harness/trajectory_file.h"
#include "apps/cli/python_script.h"

namespace murk::cli {
namespace {

// Writes `text` to `path` through a temporary file renamed over it.
void WriteAtomically(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial-" + std::to_string(::getpid());
  try {
    WriteText(partial, text);
  } catch (const std::runtime_error&) {
    std::filesystem::remove(partial);
    throw ConfigError(path + ": cannot write");
  }
  std::filesystem::rename(partial, path);
}

}  // namespace

int Evaluate(const EvalOptions& o) {
  const Trajectory gt = ReadTrajectory(o.gt_file);
  const Trajectory est = ReadTrajectory(o.est_file);
  const PosePairs pairs = Associate(gt, est, o.max_diff_s);
  if (pairs.est.size() < 3)
    throw ConfigError(o.est_file + ": only " + std::to_string(pairs.est.size()) + " poses within --max-diff " +
                      std::to_string(o.max_diff_s) + " s of " + o.gt_file + "'s stamps (3 needed)");
  const Similarity S = Align(pairs, o.alignment);
  PosePairs aligned = pairs;
  for (StampedPose& p : aligned.est) p = S.Apply(p);
  const std::vector<double> ate_errors = AbsolutePositionErrors(aligned, Similarity{});
  const ErrorStatistics ate = Statistics(ate_errors);
  const RelativeErrors rpe = RelativePoseErrors(aligned, o.delta, o.delta_unit);
  const ErrorStatistics rt = Statistics(rpe.translation_m), rr = Statistics(rpe.rotation_deg);
  const char* unit = o.delta_unit == DeltaUnit::kMeters ? "m" : "f";

  std::printf("%s against %s: %zu pairs (max diff %.3f s), align %s", o.est_file.c_str(), o.gt_file.c_str(),
              pairs.est.size(), o.max_diff_s, NameOf(o.alignment));
  if (o.alignment == Alignment::kSim3) std::printf(" (scale %.6f)", S.s);
  std::printf("\n  ATE m     rmse %.6f  mean %.6f  median %.6f  max %.6f  std %.6f\n", ate.rmse, ate.mean, ate.median,
              ate.max, ate.std);
  if (rt.count == 0)
    std::printf("  RPE %g %s  no pair that far apart (the estimate is shorter)\n", o.delta, unit);
  else
    std::printf("  RPE %g %s  %d pairs   translation rmse %.6f m  max %.6f m   rotation rmse %.6f deg  max %.6f deg\n",
                o.delta, unit, rt.count, rt.rmse, rt.max, rr.rmse, rr.max);

  if (!o.json_file.empty()) {
    nlohmann::ordered_json j;
    j["gt"] = o.gt_file;
    j["est"] = o.est_file;
    j["pairs"] = pairs.est.size();
    j["max_diff_s"] = o.max_diff_s;
    j["alignment"] = {{"method", NameOf(o.alignment)},
                      {"scale", S.s},
                      {"rotation", nlohmann::ordered_json::array()},
                      {"translation", {S.t.x(), S.t.y(), S.t.z()}}};
    for (int r = 0; r < 3; ++r) j["alignment"]["rotation"].push_back({S.R(r, 0), S.R(r, 1), S.R(r, 2)});
    j["ate"] = {{"rmse", ate.rmse}, {"mean", ate.mean}, {"median", ate.median},
                {"max", ate.max},   {"min", ate.min},   {"std", ate.std}};
    // No pair that far apart: the figures are null, not a perfect 0.
    auto fig = [&](double v) { return rt.count ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
    j["rpe"] = {{"delta", o.delta},
                {"delta_unit", unit},
                {"pairs", rt.count},
                {"trans_rmse", fig(rt.rmse)},
                {"trans_mean", fig(rt.mean)},
                {"trans_median", fig(rt.median)},
                {"trans_max", fig(rt.max)},
                {"rot_rmse_deg", fig(rr.rmse)},
                {"rot_mean_deg", fig(rr.mean)},
                {"rot_median_deg", fig(rr.median)},
                {"rot_max_deg", fig(rr.max)}};
    WriteAtomically(o.json_file, j.dump(2) + "\n");
  }
  if (!o.plot_file.empty()) {
    nlohmann::json data;
    data["title"] = o.est_file + " (align " + NameOf(o.alignment) + ")";
    char label[64];
    std::snprintf(label, sizeof label, "RPE over %g %s", o.delta, o.delta_unit == DeltaUnit::kMeters ? "m" : "frames");
    data["rpe_label"] = label;
    for (std::size_t k = 0; k < aligned.est.size(); ++k) {
      data["t"].push_back(aligned.gt[k].t_s - aligned.gt.front().t_s);
      data["gt"].push_back({aligned.gt[k].p.x(), aligned.gt[k].p.y(), aligned.gt[k].p.z()});
      data["est"].push_back({aligned.est[k].p.x(), aligned.est[k].p.y(), aligned.est[k].p.z()});
    }
    data["ate"] = ate_errors;
    data["rpe_trans"] = rpe.translation_m;
    data["rpe_rot"] = rpe.rotation_deg;
    const std::string tmp = o.plot_file + ".data-" + std::to_string(::getpid()) + ".json";
    std::ofstream(tmp) << data.dump();
    const bool ok = RunPythonScript("eval_plot.py", {tmp, o.plot_file});
    std::filesystem::remove(tmp);
    if (!ok) std::fprintf(stderr, "murk: warning: no plot (tools/eval_plot.py failed)\n");
  }
  return 0;
}

}  // namespace murk::cli
