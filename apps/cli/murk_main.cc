// The `murk` program: parse, build, loop, write.
//
//   murk run SCENARIO [--out DIR] [--seed N | --seeds LIST] [--set key=value]...
//   murk bench physics|control [--scenario FILE] [--json FILE]
//   murk eval --gt FILE --est FILE [--align …] [--json FILE] [--plot FILE.png]
//   murk identify [--vehicle FILE] [--amplitude RAD]
//   murk calibrate intrinsics|stereo|imu DATASET … (apps/cli/calibrate_command.h)
//   murk calibrate imu-noise DATASET … (apps/cli/imu_noise_command.h)
//   murk fidelity A B … (apps/cli/fidelity_command.h)
//
// Exit codes: 0 success, 1 the run failed (metrics.json says why), 2 bad
// input (3: tools/murk could not install or build).
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "models/config.h"
#include "drivers/recording.h"
#include "harness/identify.h"
#include "harness/replay.h"
#include "harness/runner.h"
#include "harness/scenario.h"
#include "harness/seed_batch.h"
#include "sim/mujoco_error.h"
#include "apps/cli/bench.h"
#include "apps/cli/calibrate_command.h"
#include "apps/cli/imu_noise_command.h"
#include "apps/cli/eval_command.h"
#include "apps/cli/fidelity_command.h"
#include "apps/cli/mask_command.h"
#include "apps/cli/python_script.h"
#include "apps/cli/render_command.h"

namespace {

// Every command: its name (a subcommand after a space), its usage lines
// and what it does.  `murk CMD --help` prints CMD's entries; `murk
// --help` all of them.
struct CommandHelp {
  const char* name;
  const char* usage;
  const char* what;
};

constexpr CommandHelp kCommands[] = {
    {"run",
     "murk run SCENARIO [--out DIR] [--seed N | --seeds 1-5] [--set key=value]... [--set-file FILE]...\n"
     "         [--threads N] [--check] [--record euroc|bag]",
     "Flies a scenario closed loop and writes a run folder with report.html (README: what a run writes).\n"
     "--seeds flies one run per seed and writes seeds.json; --check validates the scenario and stops;\n"
     "--record writes RUN/dataset/, the sensors as delivered."},
    {"trials", "murk trials SCENARIO --seeds 1-10 [--compare KEY=A,B]... [--set key=value]... [--jobs N] [--out DIR]",
     "The paper's experiment over seeds, settings compared pairwise (tools/trials.py; docs/evaluation.md)."},
    {"sweep", "murk sweep SCENARIO --grid KEY=V1,V2,... --seeds 1-5 [--jobs N | --scheduler tcp://HOST:PORT] [--out DIR]",
     "Flies every setting of a grid over seeds, locally or on a Dask cluster (tools/sweep.py; docs/scale.md)."},
    {"tune", "murk tune SCENARIO --space FILE --objective METRIC[:median|p90] --trials N --seeds 1-5 [--storage URL]",
     "Searches settings with Optuna; writes best.yaml and study.json (tools/tune.py; docs/scale.md)."},
    {"render", "murk render SCENARIO --time T --out DIR [--seed N] [--set key=value]...",
     "Both cameras' images at time T, and sheet.png."},
    {"mask", "murk mask SCENARIO --time T --out DIR [--seed N] [--set key=value]...",
     "The entropy mask and the corner candidates at time T."},
    {"bench", "murk bench physics|control|render|mask|loop|sweep [--scenario FILE] [--json FILE] [--threads N]",
     "Benchmarks: loop flies a whole scenario and prints the real-time factor and each part's CPU per\n"
     "simulated second; sweep (tools/bench_sweep.py) the Dask engine's overhead (docs/performance.md)."},
    {"bench compare", "murk bench compare OLD.json NEW.json",
     "Two benchmarks' --json files side by side: each figure, new/old, and the CPU figures more than\n"
     "1.2x slower or faster marked (docs/performance.md). Prints only: timing never fails."},
    {"bench calibrate", "murk bench calibrate [--dataset DIR] [--camera camN] [--target FILE] [--json FILE]",
     "The AprilGrid detection per image and the calibration solve, on the real EuRoC images by default."},
    {"replay", "murk replay DATASET|BAG [--calib RIG.yaml] [--out DIR] [--set estimator.key=value]...",
     "The filter on recorded data (an EuRoC folder or a ROS1 bag): a run folder with report.html\n"
     "(docs/hardware.md)."},
    {"eval",
     "murk eval --gt FILE --est FILE [--align none|posyaw|se3|sim3] [--delta D] [--delta-unit m|f]\n"
     "          [--max-diff S] [--json FILE] [--plot FILE.png]",
     "ATE and RPE of a TUM or EuRoC trajectory against ground truth, by evo's rules (docs/evaluation.md)."},
    {"identify", "murk identify [--vehicle FILE] [--amplitude RAD]",
     "The vehicle's attitude step response, identified for the MPC (docs/control.md)."},
    {"calibrate intrinsics",
     "murk calibrate intrinsics DATASET --camera camN --target FILE [--model radtan|equidistant]\n"
     "          [--out DIR] [--reference SENSOR.yaml]",
     "One camera's intrinsics from AprilGrid images (docs/calibration.md)."},
    {"calibrate stereo",
     "murk calibrate stereo DATASET --cameras cam0,cam1 --target FILE [--model radtan|equidistant]\n"
     "          [--out DIR] [--reference SENSOR0.yaml,SENSOR1.yaml]",
     "Two cameras' intrinsics and the transform between them (docs/calibration.md)."},
    {"calibrate imu",
     "murk calibrate imu DATASET --camera camN --target FILE [--intrinsics calibration.json|sensor.yaml]\n"
     "          [--out DIR] [--reference SENSOR.yaml]",
     "The camera-IMU transform and time offset (docs/calibration.md)."},
    {"calibrate imu-noise", "murk calibrate imu-noise DATASET [--span T0:T1] [--out DIR]",
     "Noise densities and random walks from a still recording (Allan deviation): a Kalibr imu.yaml."},
    {"fidelity", "murk fidelity A B [--span-a T0:T1] [--span-b T0:T1] [--json FILE] [--out DIR]",
     "Two datasets' sensors side by side: IMU spectra and image statistics (docs/sensors.md)."},
};

constexpr const char* kExitCodes =
    "exit codes: 0 done, 1 the run failed (metrics.json says why), 2 bad input, 3 the launcher could not\n"
    "install or build (tools/murk)\n";

// The usage lines of every command, or of `command` and its subcommands
// (with what each does, if `explain`); empty if there is no such command.
std::string Usage(const std::string& command = "", bool explain = true) {
  std::string out;
  for (const CommandHelp& c : kCommands) {
    const std::string name = c.name;
    if (!command.empty() && name != command && name.rfind(command + " ", 0) != 0) continue;
    out += std::string(out.empty() || (explain && !command.empty()) ? "usage: " : "       ") + c.usage + "\n";
    if (!command.empty() && explain) out += std::string(c.what) + "\n\n";
  }
  if (out.empty()) return out;
  if (!explain) return out;
  if (command.empty()) out += "murk COMMAND --help says what COMMAND does.\n";
  return out + kExitCodes;
}

// `murk … --help` or `-h`: the help of the command (and subcommand) named
// before it.
std::optional<std::string> HelpRequest(const std::vector<std::string>& args) {
  const auto h = std::find_if(args.begin(), args.end(), [](const std::string& a) { return a == "--help" || a == "-h"; });
  if (h == args.end()) return std::nullopt;
  if (h == args.begin()) return Usage();
  if (h - args.begin() >= 2) {
    const std::string sub = Usage(args[0] + " " + args[1]);
    if (!sub.empty()) return sub;
  }
  return Usage(args[0]);
}

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string TakeValue(const std::vector<std::string>& args, std::size_t& i) {
  if (i + 1 >= args.size()) throw UsageError(args[i] + " needs a value");
  return args[++i];
}

// --threads N: a whole number from 1 to 64.
int ParseThreads(const std::string& text) {
  char* end = nullptr;
  const long n = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || n < 1 || n > 64)
    throw UsageError("--threads " + text + ": expected a whole number from 1 to 64");
  return static_cast<int>(n);
}

// The default thread count: the machine's cores.
int DefaultThreads() { return std::max(1u, std::thread::hardware_concurrency()); }

// murk runs its render threads itself (a thread per camera, or one thread in
// all with --threads 1): llvmpipe renders on the calling thread instead of
// starting threads of its own for every OpenGL context.  Must be set before
// the first context; a value in the environment wins.
void RenderOnCallingThreads() { setenv("LP_NUM_THREADS", "0", /*overwrite=*/0); }

std::string DefaultOutDir(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + name + "-" + stamp;
}

// "  12.3 / 40.0 s   RTF 0.9x   ETA 0:31   error 0.042 m" on a terminal,
// refreshed in place (the error: the estimate's, against the truth).
class ProgressLine {
 public:
  ProgressLine() : enabled_(::isatty(STDERR_FILENO)), start_(Clock::now()) {}
  void operator()(double t_s, double end_s, double error_m) {
    if (!enabled_) return;
    const double wall = std::chrono::duration<double>(Clock::now() - start_).count();
    if (wall - last_ < 0.2) return;
    last_ = wall;
    const double rtf = wall > 0 ? t_s / wall : 0.0;
    const int eta = rtf > 0 ? static_cast<int>((end_s - t_s) / rtf) : 0;
    std::fprintf(stderr, "\r%8.1f / %.1f s   RTF %6.1fx   ETA %d:%02d ", t_s, end_s, rtf,
                 eta / 60, eta % 60);
    if (std::isfinite(error_m)) std::fprintf(stderr, "  error %.3f m ", error_m);
  }
  ~ProgressLine() {
    if (enabled_ && last_ > 0) std::fputs("\r\033[K", stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_;
  Clock::time_point start_;
  double last_{0.0};
};

// Plots and report.html from tools/report.py (Debian's python3-matplotlib).
// A report that cannot be made is a warning: the run's data are complete.
void WriteReport(const std::string& folder) {
  if (!murk::cli::RunPythonScript("report.py", {folder}))
    std::fprintf(stderr, "murk: warning: no report (tools/report.py failed)\n");
}

// The arguments shared by `run` and `render`.
struct ScenarioArgs {
  std::string scenario_file, out_dir;
  std::vector<std::string> overrides;
  double time_s{-1.0};
  std::optional<std::string> seeds;  // run only: --seeds LIST
  bool seed_given{false};
  bool check{false};                  // run only: --check (load and validate, run nothing; with --seeds, print them)
  int threads{DefaultThreads()};      // run only: --threads N
};

ScenarioArgs ParseScenarioArgs(const std::vector<std::string>& args, bool with_time) {
  ScenarioArgs r;
  std::string& scenario_file = r.scenario_file;
  std::string& out_dir = r.out_dir;
  std::vector<std::string>& overrides = r.overrides;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (with_time && a == "--time") {
      const std::string t = TakeValue(args, i);
      char* end = nullptr;
      r.time_s = std::strtod(t.c_str(), &end);
      if (end == t.c_str() || *end != '\0' || !(r.time_s >= 0.0 && r.time_s <= 86400.0))
        throw UsageError("--time " + t + ": expected seconds in [0, 86400]");
    } else if (a == "--out") {
      out_dir = TakeValue(args, i);
    } else if (a == "--seed") {
      overrides.push_back("seed=" + TakeValue(args, i));
      r.seed_given = true;
    } else if (!with_time && a == "--seeds") {
      r.seeds = TakeValue(args, i);
    } else if (!with_time && a == "--record") {
      overrides.push_back("output.record=" + TakeValue(args, i));
    } else if (!with_time && a == "--check") {
      r.check = true;
    } else if (!with_time && a == "--threads") {
      r.threads = ParseThreads(TakeValue(args, i));
    } else if (a == "--set") {
      overrides.push_back(TakeValue(args, i));
    } else if (a == "--set-file") {
      overrides.push_back("@" + TakeValue(args, i));
    } else if (a.rfind("--", 0) == 0) {
      throw UsageError("unknown option " + a);
    } else if (scenario_file.empty()) {
      scenario_file = a;
    } else {
      throw UsageError("unexpected argument " + a);
    }
  }
  if (scenario_file.empty()) throw UsageError(args[0] + " needs a scenario file");
  return r;
}

// `render` and `mask`: SCENARIO --time T --out DIR, then a snapshot command.
int Snapshot(const std::vector<std::string>& args,
             int (*command)(const murk::Scenario&, double, const std::string&)) {
  const ScenarioArgs a = ParseScenarioArgs(args, true);
  if (a.time_s < 0) throw UsageError(args[0] + " needs --time T");
  if (a.out_dir.empty()) throw UsageError(args[0] + " needs --out DIR");
  // A snapshot flies the mission on ground truth up to its time: it shows
  // the scene and the cameras, not the filter.
  std::vector<std::string> overrides = a.overrides;
  overrides.push_back("control.state_source=groundtruth");
  return command(murk::LoadScenario(a.scenario_file, overrides), a.time_s, a.out_dir);
}

// The filter's scores of one run, when it ran.
// A metric with `digits` decimals, or "-" where it is null.
std::string Figure(const murk::EstimatorMetrics::Number& v, int digits) {
  if (!v || !std::isfinite(*v)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, *v);
  return text;
}

void PrintEstimator(const murk::RunMetrics& m) {
  if (!m.estimator) return;
  const murk::EstimatorMetrics& e = *m.estimator;
  const bool short_path = !e.drift_percent && e.distance_m && *e.distance_m < 1.0;
  std::printf("  drift_percent     %s%s\n  ate_rmse_m        %s\n  nees_position     %s\n  diverged          %s\n",
              Figure(e.drift_percent, 2).c_str(), short_path ? " (the truth moved under 1 m)" : "",
              Figure(e.ate_rmse_m, 3).c_str(), Figure(e.nees_position_mean, 1).c_str(), e.diverged ? "yes" : "no");
}

// --seeds: the batch of harness/seed_batch.h, a line per seed and the summary.
int RunBatch(const ScenarioArgs& a) {
  if (a.seed_given) throw UsageError("--seed and --seeds exclude each other");
  const std::vector<std::uint64_t> seeds = murk::ParseSeedList(*a.seeds);
  const std::string name = murk::LoadScenario(a.scenario_file, a.overrides).params.name;
  const std::string out_dir = a.out_dir.empty() ? DefaultOutDir(name) : a.out_dir;
  std::vector<murk::SeedRun> runs;
  {
    ProgressLine progress;
    runs = murk::RunSeeds(
        a.scenario_file, a.overrides, seeds, out_dir,
        [&](std::size_t i, double t, double end, double error_m) {
          progress(static_cast<double>(i) * end + t, seeds.size() * end, error_m);
        },
        WriteReport, a.threads);
  }
  std::printf("%s/seeds.json\n  seed  status  drift %%   ATE m   NEES  diverged\n", out_dir.c_str());
  for (const murk::SeedRun& r : runs) {
    if (r.metrics.estimator) {
      const murk::EstimatorMetrics& e = *r.metrics.estimator;
      std::printf("  %4llu  %-6s  %7s  %6s  %5s  %s\n", static_cast<unsigned long long>(r.seed),
                  r.metrics.status.c_str(), Figure(e.drift_percent, 2).c_str(), Figure(e.ate_rmse_m, 3).c_str(),
                  Figure(e.nees_position_mean, 1).c_str(), e.diverged ? "yes" : "no");
    } else {
      std::printf("  %4llu  %s\n", static_cast<unsigned long long>(r.seed), r.metrics.status.c_str());
    }
  }
  const murk::SeedSummary s = murk::SummarizeSeeds(runs);
  if (s.drift_percent_median)
    std::printf("  median drift %.2f %% (max %.2f), median ATE %.3f m, average NEES %.2f, %d of %d diverged\n",
                *s.drift_percent_median, *s.drift_percent_max, *s.ate_rmse_m_median, *s.nees_position_average,
                s.diverged_runs, s.runs);
  return s.failed_runs == 0 ? 0 : 1;
}

int Run(const std::vector<std::string>& args) {
  const ScenarioArgs a = ParseScenarioArgs(args, false);
  RenderOnCallingThreads();
  if (a.check) {  // what a driver (murk trials) asks before it runs anything
    murk::LoadScenario(a.scenario_file, a.overrides);
    if (a.seeds) {  // and the seeds, as a batch reads them
      std::printf("seeds:");
      for (const std::uint64_t seed : murk::ParseSeedList(*a.seeds)) std::printf(" %llu", static_cast<unsigned long long>(seed));
      std::printf("\n");
    }
    std::printf("%s: ok\n", a.scenario_file.c_str());
    return 0;
  }
  if (a.seeds) return RunBatch(a);
  const murk::Scenario scenario = murk::LoadScenario(a.scenario_file, a.overrides);
  std::string out_dir = a.out_dir.empty() ? DefaultOutDir(scenario.params.name) : a.out_dir;
  murk::RunMetrics m;
  {
    ProgressLine progress;
    m = murk::RunScenario(
        scenario, out_dir, [&](double t, double end, double error_m) { progress(t, end, error_m); }, WriteReport, a.threads);
  }
  std::printf("%s/report.html: %s\n", out_dir.c_str(), m.status.c_str());
  std::printf("  tracking_rmse_m   %.4f\n  max_tilt_deg      %.2f\n  landed            %s\n"
              "  sim_duration_s    %.1f\n  real_time_factor  %.1f\n",
              m.tracking_rmse_m, m.max_tilt_deg, m.landed ? "yes" : "no", m.sim_duration_s,
              m.real_time_factor);
  PrintEstimator(m);
  return m.status == "ok" ? 0 : 1;
}

int Bench(const std::vector<std::string>& args) {
  if (args.size() < 2) throw UsageError("bench needs a target: physics, control, render, mask, loop, calibrate, compare");
  const std::string target = args[1];
  if (target == "compare") {
    if (args.size() != 4) throw UsageError("bench compare needs two files: OLD.json NEW.json");
    return murk::cli::BenchCompare(args[2], args[3]);
  }
  if (target == "calibrate") {
    // The real EuRoC calibration images unless told otherwise.
    std::string dataset = std::string(MURK_SOURCE_DIR) + "/../shared/data/euroc_calib_aprilgrid", camera = "cam0",
                target_file, json_file;
    for (std::size_t i = 2; i < args.size(); ++i) {
      if (args[i] == "--dataset") dataset = TakeValue(args, i);
      else if (args[i] == "--camera") camera = TakeValue(args, i);
      else if (args[i] == "--target") target_file = TakeValue(args, i);
      else if (args[i] == "--json") json_file = TakeValue(args, i);
      else throw UsageError("unknown option " + args[i]);
    }
    if (target_file.empty()) target_file = dataset + "/target.yaml";
    return murk::cli::BenchCalibrate(dataset, camera, target_file, json_file);
  }
  const bool camera_target = target == "render" || target == "mask" || target == "loop";
  std::string scenario_file =
      std::string(MURK_SOURCE_DIR) +
      (camera_target ? "/scenarios/mine_dust.yaml"
                     : target == "control" ? "/scenarios/shop_plan.yaml" : "/scenarios/hover.yaml");
  std::string json_file;
  int threads = DefaultThreads();
  for (std::size_t i = 2; i < args.size(); ++i) {
    if (args[i] == "--scenario") scenario_file = TakeValue(args, i);
    else if (args[i] == "--json") json_file = TakeValue(args, i);
    else if (args[i] == "--threads" && (target == "render" || target == "loop")) threads = ParseThreads(TakeValue(args, i));
    else if (args[i].rfind("--", 0) != 0 && (target == "render" || target == "loop")) scenario_file = args[i];
    else throw UsageError("unknown option " + args[i]);
  }
  RenderOnCallingThreads();
  if (target == "physics") return murk::cli::BenchPhysics(scenario_file, json_file);
  if (target == "control") return murk::cli::BenchControl(scenario_file, json_file);
  if (target == "render") return murk::cli::BenchRender(scenario_file, json_file, threads);
  if (target == "mask") return murk::cli::BenchMask(scenario_file, json_file);
  if (target == "loop") return murk::cli::BenchLoop(scenario_file, json_file, threads);
  throw UsageError("unknown bench target " + target + " (targets: physics, control, render, mask, loop, calibrate, compare)");
}

// A positive number for `option`, or a UsageError naming it.
double ParsePositive(const std::string& option, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(v > 0.0) || !std::isfinite(v))
    throw UsageError(option + " " + text + ": expected a positive number");
  return v;
}

int Eval(const std::vector<std::string>& args) {
  murk::cli::EvalOptions o;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--gt") o.gt_file = TakeValue(args, i);
    else if (a == "--est") o.est_file = TakeValue(args, i);
    else if (a == "--json") o.json_file = TakeValue(args, i);
    else if (a == "--plot") o.plot_file = TakeValue(args, i);
    else if (a == "--delta") o.delta = ParsePositive(a, TakeValue(args, i));
    else if (a == "--max-diff") o.max_diff_s = ParsePositive(a, TakeValue(args, i));
    else if (a == "--align") {
      const std::string v = TakeValue(args, i);
      const auto alignment = murk::ParseAlignment(v);
      if (!alignment) throw UsageError("--align " + v + ": expected none, posyaw, se3 or sim3");
      o.alignment = *alignment;
    } else if (a == "--delta-unit") {
      const std::string v = TakeValue(args, i);
      if (v != "m" && v != "f") throw UsageError("--delta-unit " + v + ": expected m (metres) or f (frames)");
      o.delta_unit = v == "m" ? murk::DeltaUnit::kMeters : murk::DeltaUnit::kFrames;
    } else {
      throw UsageError("unknown option " + a);
    }
  }
  if (o.gt_file.empty() || o.est_file.empty()) throw UsageError("eval needs --gt FILE and --est FILE");
  if (o.delta_unit == murk::DeltaUnit::kFrames && o.delta != std::floor(o.delta))
    throw UsageError("--delta " + std::to_string(o.delta) + ": a delta in frames is a whole number");
  return murk::cli::Evaluate(o);
}

// `murk replay DATASET|BAG`: the filter on recorded data (harness/replay.h).
int Replay(const std::vector<std::string>& args) {
  std::string dataset_path, out_dir, rig;
  std::vector<std::string> overrides;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--out") out_dir = TakeValue(args, i);
    else if (a == "--calib") rig = TakeValue(args, i);
    else if (a == "--set") overrides.push_back(TakeValue(args, i));
    else if (a == "--set-file") overrides.push_back("@" + TakeValue(args, i));
    else if (a.rfind("--", 0) == 0) throw UsageError("unknown option " + a);
    else if (dataset_path.empty()) dataset_path = a;
    else throw UsageError("unexpected argument " + a);
  }
  if (dataset_path.empty()) throw UsageError("replay needs a dataset folder or a bag");
  const std::filesystem::path path = std::filesystem::path(dataset_path).lexically_normal();
  const murk::ReplayParams params =
      murk::LoadReplayParams(murk::RecordedSettingsFile(dataset_path), overrides);
  const std::unique_ptr<murk::drivers::SensorSource> source = murk::drivers::OpenRecording(dataset_path, rig);
  const std::string name = (path.has_filename() ? path : path.parent_path()).stem().string();
  if (out_dir.empty()) out_dir = DefaultOutDir("replay-" + (name.empty() ? std::string("dataset") : name));
  const nlohmann::ordered_json m = murk::RunReplay(*source, dataset_path, params, out_dir);
  WriteReport(out_dir);
  std::printf("%s/metrics.json: %s\n", out_dir.c_str(), m["status"].get<std::string>().c_str());
  for (const char* key : {"frames_visible", "frames_thermal", "frames_skipped_late", "final_position_error_m",
                          "max_position_error_m", "ate_rmse_m", "gravity_error_deg", "gyro_bias_error_rad_s",
                          "estimator_ms_per_frame_mean", "time_offset_ms_visible", "time_offset_ms_thermal",
                          "features_inserted", "diverged", "resets", "path"})
    if (!m[key].is_null()) std::printf("  %-28s %s\n", key, m[key].dump().c_str());
  for (const auto& r : m["reset_events"])
    std::printf("  reset at %.2f s: %s\n", r["t"].get<double>(), r["cause"].get<std::string>().c_str());
  for (const std::string& c : source->unused_cameras())
    std::printf("  (%s not used: the filter has one visible and one thermal camera)\n", c.c_str());
  return m["status"] == "ok" ? 0 : 1;
}

// The comma-separated items of `text` ("cam0,cam1").
std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  for (std::size_t comma; (comma = text.find(',', start)) != std::string::npos; start = comma + 1)
    items.push_back(text.substr(start, comma - start));
  items.push_back(text.substr(start));
  return items;
}

// "T0:T1", seconds with T0 < T1, for `option`.
std::pair<double, double> ParseSpan(const std::string& option, const std::string& text) {
  const std::size_t colon = text.find(':');
  char* end = nullptr;
  const std::string lo = text.substr(0, colon), hi = colon == std::string::npos ? "" : text.substr(colon + 1);
  const double t0 = std::strtod(lo.c_str(), &end);
  const bool lo_ok = !lo.empty() && *end == '\0';
  const double t1 = std::strtod(hi.c_str(), &end);
  const bool hi_ok = !hi.empty() && *end == '\0';
  if (!lo_ok || !hi_ok || !(t0 >= 0.0) || !(t1 > t0) || !std::isfinite(t1))
    throw murk::ConfigError(option + " " + text + ": expected T0:T1, seconds from the first sample, 0 <= T0 < T1");
  return {t0, t1};
}

// `murk fidelity A B …` (apps/cli/fidelity_command.h).
int Fidelity(const std::vector<std::string>& args) {
  murk::cli::FidelityOptions o;
  std::vector<std::string> datasets;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--span-a") o.span_a = ParseSpan(a, TakeValue(args, i));
    else if (a == "--span-b") o.span_b = ParseSpan(a, TakeValue(args, i));
    else if (a == "--json") o.json_file = TakeValue(args, i);
    else if (a == "--out") o.out_dir = TakeValue(args, i);
    else if (a.rfind("--", 0) == 0) throw UsageError("unknown option " + a);
    else datasets.push_back(a);
  }
  if (datasets.size() != 2) throw UsageError("fidelity needs two datasets, A and B");
  o.a = datasets[0];
  o.b = datasets[1];
  return murk::cli::RunFidelity(o);
}

// `murk calibrate intrinsics|stereo|imu DATASET …` (apps/cli/calibrate_command.h).
int Calibrate(const std::vector<std::string>& args) {
  if (args.size() >= 2 && args[1] == "imu-noise") {
    murk::calibration::ImuNoiseOptions o;
    for (std::size_t i = 2; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (a == "--span") o.span = ParseSpan(a, TakeValue(args, i));
      else if (a == "--out") o.out_dir = TakeValue(args, i);
      else if (a.rfind("--", 0) == 0) throw UsageError("unknown option " + a);
      else if (o.dataset.empty()) o.dataset = a;
      else throw UsageError("calibrate imu-noise takes one dataset");
    }
    if (o.dataset.empty()) throw UsageError("calibrate imu-noise needs a dataset");
    if (o.out_dir.empty()) o.out_dir = DefaultOutDir("calib-imu-noise");
    return murk::calibration::CalibrateImuNoise(o);
  }
  if (args.size() < 2 || (args[1] != "intrinsics" && args[1] != "stereo" && args[1] != "imu"))
    throw UsageError("calibrate needs intrinsics, stereo, imu or imu-noise");
  const bool stereo = args[1] == "stereo", imu = args[1] == "imu";
  murk::calibration::CalibrateOptions o;
  for (std::size_t i = 2; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == (stereo ? "--cameras" : "--camera")) o.cameras = SplitCommas(TakeValue(args, i));
    else if (a == "--target") o.target_file = TakeValue(args, i);
    else if (a == "--out") o.out_dir = TakeValue(args, i);
    else if (a == "--reference") o.references = SplitCommas(TakeValue(args, i));
    else if (imu && a == "--intrinsics") o.intrinsics_file = TakeValue(args, i);
    else if (!imu && a == "--model") {
      const std::string v = TakeValue(args, i);
      const std::optional<murk::DistortionModel> model = murk::ValueOfName<murk::DistortionModel>(v);
      if (!model) throw UsageError("--model " + v + ": expected radtan or equidistant");
      o.model = *model;
    } else if (a.rfind("--", 0) == 0) throw UsageError("unknown option " + a);
    else if (o.dataset.empty()) o.dataset = a;
    else throw UsageError("unexpected argument " + a);
  }
  const std::size_t cameras = stereo ? 2 : 1;
  if (o.dataset.empty()) throw UsageError("calibrate " + args[1] + " needs a dataset folder");
  if (o.cameras.size() != cameras || std::count(o.cameras.begin(), o.cameras.end(), "") > 0 ||
      (stereo && o.cameras[0] == o.cameras[1]))
    throw UsageError(stereo ? "calibrate stereo needs --cameras camA,camB (two different cameras)"
                            : "calibrate " + args[1] + " needs --camera camN");
  if (o.target_file.empty()) throw UsageError("calibrate " + args[1] + " needs --target FILE");
  if (!o.references.empty() && o.references.size() != cameras)
    throw UsageError("--reference: expected " + std::to_string(cameras) + " sensor.yaml file(s)");
  if (o.out_dir.empty())
    o.out_dir = DefaultOutDir("calib-" + o.cameras[0] + (stereo ? "-" + o.cameras[1] : imu ? "-imu" : ""));
  if (imu) return murk::calibration::CalibrateImu(o);
  return stereo ? murk::calibration::CalibrateStereo(o) : murk::calibration::CalibrateIntrinsics(o);
}

// Step-response identification of the attitude response; prints the
// vehicle-spec lines the linear MPC reads.
int Identify(const std::vector<std::string>& args) {
  std::string vehicle = std::string(MURK_SOURCE_DIR) + "/models/vehicles/m100.yaml";
  murk::StepExperiment experiment;
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--vehicle") {
      vehicle = TakeValue(args, i);
    } else if (args[i] == "--amplitude") {
      const std::string v = TakeValue(args, i);
      char* end = nullptr;
      experiment.amplitude_rad = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(std::abs(experiment.amplitude_rad) > 0.0) ||
          std::abs(experiment.amplitude_rad) > 0.5)
        throw UsageError("--amplitude: expected a step in (0, 0.5] rad, got '" + v + "'");
    } else {
      throw UsageError("unknown option " + args[i]);
    }
  }
  const murk::controller::AttitudeControlParams autopilot;  // the default gains
  std::printf("%s: %.3f rad steps, autopilot gains of control.attitude defaults\n", vehicle.c_str(),
              experiment.amplitude_rad);
  std::string yaml;
  for (const char* axis : {"roll", "pitch"}) {
    experiment.axis = axis;
    const auto response = murk::RecordAttitudeStep(vehicle, autopilot, experiment);
    const auto model = murk::controller::FitFirstOrderStep(response);
    std::printf("  %-5s  time constant %.4f s   gain %.4f   fit rms %.2e rad   worst %.1f %% of the step\n",
                axis, model.time_constant_s, model.gain, model.rms_error,
                100.0 * murk::controller::RelativeStepError(model, response));
    char line[160];
    std::snprintf(line, sizeof line, "%s_time_constant_s: %.4f\n%s_gain: %.4f\n", axis,
                  model.time_constant_s, axis, model.gain);
    yaml += line;
  }
  std::printf("\n# for %s:\n%s", vehicle.c_str(), yaml.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Image formation allocates frame-sized buffers every frame; keep freed
  // ones in the heap instead of returning them to the kernel, which would
  // page-fault them in again (a third of the frame time under virtualisation).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.empty()) {
      std::fputs(Usage().c_str(), stderr);
      return 2;
    }
    if (args[0] == "help") args[0] = "--help";
    if (const std::optional<std::string> help = HelpRequest(args)) {
      if (help->empty()) throw UsageError("unknown command " + args[0]);
      std::fputs(help->c_str(), stdout);
      return 0;
    }
    if (args[0] == "run") return Run(args);
    if (args[0] == "bench") return Bench(args);
    if (args[0] == "render") return Snapshot(args, murk::cli::RenderSnapshot);
    if (args[0] == "mask") return Snapshot(args, murk::cli::MaskSnapshot);
    if (args[0] == "identify") return Identify(args);
    if (args[0] == "eval") return Eval(args);
    if (args[0] == "replay") return Replay(args);
    if (args[0] == "calibrate") return Calibrate(args);
    if (args[0] == "fidelity") return Fidelity(args);
    throw UsageError("unknown command " + args[0]);
  } catch (const UsageError& e) {
    const std::string own = args.empty() ? "" : Usage(args[0], /*explain=*/false);
    std::fprintf(stderr, "murk: %s\n%s", e.what(), own.empty() ? Usage().c_str() : own.c_str());
    return 2;
  } catch (const murk::ConfigError& e) {
    std::fprintf(stderr, "murk: %s\n", e.what());
    return 2;
  } catch (const murk::sim::MujocoError& e) {
    std::fprintf(stderr, "murk: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "murk: error: %s\n", e.what());
    return 1;
  }
}
