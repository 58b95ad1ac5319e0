#include "apps/cli/bench.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "controller/figure8_trajectory.h"
#include "controller/linear_mpc.h"
#include "controller/path_planner.h"
#include "harness/flight_loop.h"
#include "harness/runner.h"
#include "harness/scenario.h"
#include "sim/camera_system.h"
#include "sim/image_view.h"
#include "sim/renderer.h"
#include "estimator/entropy_mask.h"
#include "estimator/feature_candidates.h"
#include <opencv2/features2d.hpp>
#include "sim/occupancy_builder.h"
#include "sim/world.h"
#include "calibration/image_set.h"
#include "calibration/opencv_calibration.h"
#include "calibration/rig_calibration.h"
#include "calibration/target.h"

namespace murk::cli {
namespace {

// The console table, plus the counters of each run kept for the summary.
class Reporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    // With repetitions, the median aggregate is the figure.
    for (const auto& r : runs)
      if (r.run_type == Run::RT_Iteration ? r.repetitions <= 1 : r.aggregate_name == "median")
        for (const auto& [name, counter] : r.counters) figures[name] = counter.value;
  }
  std::map<std::string, double> figures;
};

// Counter `name`: milliseconds per iteration (the inverse of the rate).
void MsPerIteration(benchmark::State& state, const char* name) {
  state.counters[name] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3,
                                            benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// Each iteration flies one simulated second of the scenario (a fresh loop,
// untimed, when it ends), so the iteration rate is the real-time factor:
// sets the counter real_time_factor, returns the physics steps per iteration.
std::int64_t FlySimulatedSeconds(const Scenario& scenario, benchmark::State& state, int threads = 1) {
  auto loop = std::make_unique<FlightLoop>(scenario, threads);
  const std::int64_t steps = ToNanoseconds(1.0) / loop->world().timestep_ns();
  for (auto _ : state) {
    for (std::int64_t i = 0; i < steps; ++i) {
      if (loop->done()) {
        state.PauseTiming();
        loop = std::make_unique<FlightLoop>(scenario, threads);
        state.ResumeTiming();
      }
      // The frames are left to their lanes (their scene pools bound how far
      // the physics runs ahead), as a run's consumer would take them.
      benchmark::DoNotOptimize(loop->Step(/*await_frames=*/false));
    }
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  return steps;
}

int Finish(const std::map<std::string, double>& figures, const std::string& json_file) {
  nlohmann::ordered_json j;
  std::printf("\n%-24s %12s\n", "figure", "value");
  for (const auto& [name, value] : figures) {
    std::printf("%-24s %12.6g\n", name.c_str(), value);
    j[name] = value;
  }
  if (!json_file.empty()) {
    std::ofstream out(json_file);
    out << j.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "murk: %s: cannot write\n", json_file.c_str());
      return 2;
    }
  }
  return 0;
}

// The benchmarks of parts (physics, cameras, mask, control) fly the mission
// on ground truth: they time a part, not the filter.
const std::string kOnGroundTruth = "control.state_source=groundtruth";

}  // namespace

int BenchPhysics(const std::string& scenario_file, const std::string& json_file) {
  const Scenario scenario = LoadScenario(scenario_file, {kOnGroundTruth});
  benchmark::RegisterBenchmark("physics_imu_control/1_sim_second", [&](benchmark::State& state) {
    const std::int64_t steps = FlySimulatedSeconds(scenario, state);
    state.counters["us_per_physics_step"] = benchmark::Counter(
        static_cast<double>(state.iterations() * steps) * 1e-6,
        benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  })->Unit(benchmark::kMillisecond)->MinTime(3.0);
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::ClearRegisteredBenchmarks();
  return Finish(reporter.figures, json_file);
}

namespace {

void PerFrame(benchmark::State& state, const char* name, const std::function<void()>& fn) {
  for (auto _ : state) fn();
  MsPerIteration(state, name);
}

// murk bench render's pieces: a loop flown to 3 s (dust lifted, exposure
// settled) for the per-frame figures, and a renderer of the bench's own for
// the bare renders and the stages alone.
class RenderBench {
 public:
  RenderBench(const Scenario& scenario, int threads)
      : scenario_(scenario),
        loop_(scenario, threads),
        rig_(scenario.rig()),
        bare_(loop_.world().model(), std::max(rig_.visible.intrinsics.width, rig_.thermal.intrinsics.width),
              std::max(rig_.visible.intrinsics.height, rig_.thermal.intrinsics.height), scenario.params.render.shadows) {
    while (loop_.time_ns() < ToNanoseconds(3.0) && !loop_.done()) loop_.Step();
    if (scenario.params.obscurants.fog.enabled)
      fog_ = std::make_unique<sim::FogField>(scenario.params.obscurants.fog, 1);
  }

  /// Each camera's whole capture against a bare render of its view.
  void RegisterRenders() {
    sim::CameraSystem& cams = *loop_.cameras();
    if (cams.visible_enabled()) {
      benchmark::RegisterBenchmark("render/visible_full", [&](benchmark::State& st) {
        PerFrame(st, "visible_ms", [&] { benchmark::DoNotOptimize(cams.CaptureVisible(loop_.world())); });
      })->Unit(benchmark::kMillisecond)->UseRealTime();
      benchmark::RegisterBenchmark("render/visible_bare", [&](benchmark::State& st) {
        const sim::RenderView v = BareView(cams.visible()->geometry(), rig_.visible.mount);
        PerFrame(st, "visible_bare_ms", [&] { bare_.RenderColor(model(), data(), v, &a_, &b_); });
      })->Unit(benchmark::kMillisecond)->UseRealTime();
    }
    if (cams.thermal_enabled()) {
      benchmark::RegisterBenchmark("render/thermal_full", [&](benchmark::State& st) {
        PerFrame(st, "thermal_ms", [&] { benchmark::DoNotOptimize(cams.CaptureThermal(loop_.world())); });
      })->Unit(benchmark::kMillisecond)->UseRealTime();
      benchmark::RegisterBenchmark("render/thermal_bare", [&](benchmark::State& st) {
        const sim::RenderView v = BareView(cams.thermal()->geometry(), rig_.thermal.mount);
        PerFrame(st, "thermal_bare_ms", [&] { bare_.RenderColor(model(), data(), v, &a_, &b_); });
      })->Unit(benchmark::kMillisecond)->UseRealTime();
    }
  }

  /// Each stage alone, on a render of the same view: image formation per
  /// camera (fog and dust as at 3 s) and one 20 ms step of the dust.
  void RegisterStages() {
    sim::CameraSystem& cams = *loop_.cameras();
    if (cams.visible_enabled()) {
      benchmark::RegisterBenchmark("stage/visible_formation", [&](benchmark::State& st) {
        sim::VisibleCamera camera(rig_.visible, 1);
        cv::Mat rgb, depth;
        bare_.RenderColor(model(), data(), RenderViewOf(camera.geometry(), rig_.visible.mount), &rgb, &depth);
        const sim::ImagingConditions c = Conditions(rig_.visible.mount);
        PerFrame(st, "visible_formation_ms", [&] { benchmark::DoNotOptimize(camera.Form(rgb, depth, c, loop_.time_ns())); });
      })->Unit(benchmark::kMillisecond)->UseRealTime();
    }
    if (cams.thermal_enabled()) {
      benchmark::RegisterBenchmark("stage/thermal_formation", [&](benchmark::State& st) {
        std::vector<ThermalMaterial> per_geom;
        for (int g = 0; g < loop_.world().geom_count(); ++g)
          per_geom.push_back(scenario_.materials.Find(loop_.world().GeomMaterial(g)));
        sim::ThermalCamera camera(rig_.thermal, scenario_.materials.air_temperature_c, std::move(per_geom),
                                  sim::GeomSurfaces(loop_.world()), 1);
        cv::Mat ids, depth;
        bare_.RenderGeomIds(model(), data(), RenderViewOf(camera.geometry(), rig_.thermal.mount), &ids, &depth);
        const sim::ImagingConditions c = Conditions(rig_.thermal.mount);
        PerFrame(st, "thermal_formation_ms", [&] { benchmark::DoNotOptimize(camera.Form(ids, depth, c, loop_.time_ns())); });
      })->Unit(benchmark::kMillisecond)->UseRealTime();
    }
    if (cams.dust()) {
      benchmark::RegisterBenchmark("stage/dust_step_20ms", [&](benchmark::State& st) {
        sim::DustCloud dust = *cams.dust();
        const VehicleState s = loop_.world().State();
        PerFrame(st, "dust_step_ms", [&] {
          dust.Step(0.02, s.p_W_B, loop_.world().ThrustRatio(), loop_.world().ground_height_m());
        });
        st.counters["dust_particles"] = static_cast<double>(cams.dust()->particles().size());
      })->Unit(benchmark::kMillisecond)->UseRealTime();
    }
  }

 private:
  const mjModel_* model() const { return loop_.world().model(); }
  const mjData_* data() const { return loop_.world().data(); }
  // The camera's view at its own resolution (no supersampling).
  sim::RenderView BareView(const sim::CameraGeometry& g, const CameraMount& mount) {
    sim::RenderView v;
    const CameraIntrinsics& k = g.model().intrinsics();
    v.width = k.width;
    v.height = k.height;
    v.f_px = k.fx;
    v.cx = k.cx;
    v.cy = k.cy;
    v.T_W_C = loop_.cameras()->T_W_C(loop_.world(), mount);
    return v;
  }
  // The view the camera renders (its render resolution).
  sim::RenderView RenderViewOf(const sim::CameraGeometry& g, const CameraMount& mount) {
    sim::RenderView v = g.render_view();
    v.T_W_C = loop_.cameras()->T_W_C(loop_.world(), mount);
    return v;
  }
  sim::ImagingConditions Conditions(const CameraMount& mount) {
    sim::ImagingConditions c;
    c.T_W_C = loop_.cameras()->T_W_C(loop_.world(), mount);
    c.t_s = ToSeconds(loop_.time_ns());
    c.fog = fog_.get();
    c.dust = loop_.cameras()->dust();
    c.led = loop_.world().Light(scenario_.params.render.led_light);
    return c;
  }

  const Scenario& scenario_;
  FlightLoop loop_;
  const CameraRig rig_;
  sim::Renderer bare_;
  std::unique_ptr<sim::FogField> fog_;
  cv::Mat a_, b_;
};

}  // namespace

int BenchRender(const std::string& scenario_file, const std::string& json_file, int threads) {
  const Scenario scenario = LoadScenario(scenario_file, {kOnGroundTruth});
  if (!scenario.params.HasCameras())
    throw ConfigError(scenario_file + ": sensors.rig: the scenario has no cameras to benchmark");
  RenderBench bench(scenario, threads);
  bench.RegisterRenders();
  bench.RegisterStages();
  benchmark::RegisterBenchmark("sim/cameras_at_full_rate", [&](benchmark::State& st) {
    FlySimulatedSeconds(scenario, st, threads);
  })->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5.0);
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::ClearRegisteredBenchmarks();
  auto& f = reporter.figures;
  if (f.count("visible_ms") && f.count("thermal_ms"))
    f["overhead_ratio"] = std::max(f["visible_ms"] / f["visible_bare_ms"], f["thermal_ms"] / f["thermal_bare_ms"]);
  for (const char* camera : {"visible", "thermal"}) {
    const std::string c(camera);
    if (f.count(c + "_formation_ms")) f[c + "_formation_over_bare"] = f[c + "_formation_ms"] / f[c + "_bare_ms"];
  }
  return Finish(reporter.figures, json_file);
}

int BenchLoop(const std::string& scenario_file, const std::string& json_file, int threads) {
  const Scenario scenario = LoadScenario(scenario_file, {});  // as `murk run` flies it: closed loop if so set
  char scratch_template[] = "/tmp/murk-bench-loop-XXXXXX";
  if (!::mkdtemp(scratch_template)) throw std::runtime_error("cannot make a scratch folder in /tmp");
  const std::filesystem::path scratch(scratch_template);
  RunMetrics m;
  try {
    m = RunScenario(scenario, (scratch / "run").string(), nullptr, nullptr, threads);
  } catch (...) {
    std::filesystem::remove_all(scratch);
    throw;
  }
  std::filesystem::remove_all(scratch);
  if (m.status != "ok") throw std::runtime_error(scenario_file + ": the flight failed: " + m.status);

  std::map<std::string, double> figures;
  figures["real_time_factor"] = m.real_time_factor;
  figures["threads"] = threads;
  figures["sim_duration_s"] = m.sim_duration_s;
  const nlohmann::ordered_json per_s = m.cpu.PerSimSecond(m.sim_duration_s);
  std::printf("%s, %d thread%s: %.1f s simulated in %.1f s, real-time factor %.2f\n\n", scenario.params.name.c_str(),
              threads, threads == 1 ? "" : "s", m.sim_duration_s, m.wall_time_s, m.real_time_factor);
  std::printf("%-20s %14s %8s\n", "part", "CPU s per s", "share");
  const double total = per_s["total"].get<double>();
  for (const auto& [part, value] : per_s.items()) {
    const double v = value.get<double>();
    figures["cpu_" + part] = v;
    if (part == "total") continue;
    figures["share_" + part] = total > 0 ? v / total : 0.0;
    std::printf("%-20s %14.3f %7.1f%%\n", part.c_str(), v, total > 0 ? 100.0 * v / total : 0.0);
  }
  std::printf("%-20s %14.3f\n", "total", total);
  return Finish(figures, json_file);
}

int BenchControl(const std::string& scenario_file, const std::string& json_file) {
  const Scenario scenario = LoadScenario(scenario_file, {kOnGroundTruth});
  const ScenarioParams& p = scenario.params;

  // One MPC update on the figure-8 reference at 2 m/s, the state slightly off
  // the reference so that the QP has work; per-call times for the quantiles.
  benchmark::RegisterBenchmark("mpc_update/figure8", [&](benchmark::State& state) {
    controller::LinearMpc mpc(p.control.mpc, scenario.vehicle);
    const controller::Figure8Trajectory ref(controller::Figure8Params{}, 0.0);
    std::vector<double> ms;
    double t = 0.0;
    for (auto _ : state) {
      const controller::TrajectoryPoint r = ref.Sample(t);
      VehicleState s;
      s.p_W_B = r.p_W + Eigen::Vector3d(0.05 * std::sin(3 * t), 0.03, -0.02);
      s.v_W = r.v_W;
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(mpc.Update(ref, t, s, 0.01));
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      t = std::fmod(t + 0.01, ref.duration_s());
    }
    std::sort(ms.begin(), ms.end());
    const double median = ms[ms.size() / 2];
    const double p99 = ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * ms.size()))];
    double mean = 0.0;
    for (double v : ms) mean += v;
    mean /= static_cast<double>(ms.size());
    state.counters["mpc_ms_median"] = median;
    state.counters["mpc_ms_p99"] = p99;
    // CPU share of one core at the control rate.
    state.counters["mpc_cpu_fraction"] = mean * 1e-3 * p.control.rate_hz;
  })->Unit(benchmark::kMicrosecond)->MinTime(2.0);

  // Time to RRT-Connect's first solution in the scenario's world (grid built
  // once, outside the timing).
  // The grid outlives the registration: the benchmark runs after this block.
  std::unique_ptr<OccupancyGrid> grid_ptr;
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), goal = Eigen::Vector3d::Zero();
  if (p.mission.type == controller::MissionType::kGoal) {
    sim::World world(p.world, scenario.vehicle);
    const sim::ObstacleField obstacles(world);
    grid_ptr = std::make_unique<OccupancyGrid>(sim::BuildOccupancyGrid(obstacles, p.planning.grid));
    const Eigen::Vector3d rest = world.State().p_W_B;
    goal = p.mission.goal.position_m;
    start = Eigen::Vector3d(rest.x(), rest.y(), goal.z());
    const OccupancyGrid& grid = *grid_ptr;
    benchmark::RegisterBenchmark("plan/first_solution", [&grid, &start, &goal, &p](benchmark::State& state) {
      controller::PathPlannerParams params = p.planning.planner;
      params.max_iterations = 1;  // RRT-Connect only, then a token anytime step
      std::vector<double> first;
      for (auto _ : state) first.push_back(controller::PlanPath(grid, start, goal, params, 1).first_solution_s);
      std::sort(first.begin(), first.end());
      state.counters["plan_first_solution_s"] = first[first.size() / 2];
    })->Unit(benchmark::kMillisecond)->MinTime(2.0);
  }
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::ClearRegisteredBenchmarks();
  return Finish(reporter.figures, json_file);
}

int BenchMask(const std::string& scenario_file, const std::string& json_file) {
  const Scenario scenario = LoadScenario(scenario_file, {kOnGroundTruth});
  if (!scenario.params.HasCameras() || !scenario.params.sensors.thermal.enabled)
    throw ConfigError(scenario_file + ": sensors.thermal: the benchmark needs the 640x512 thermal camera");
  // A 640 × 512 thermal frame of the scenario after 2 s.
  FlightLoop loop(scenario);
  Image frame;
  while (loop.time_ns() < ToNanoseconds(2.0) && !loop.done())
    for (const auto& f : loop.Step().frames)
      if (f.image.camera == CameraId::kThermal) frame = f.image;
  const cv::Mat image = sim::AsMat(frame);
  const estimator::EstimatorParams& ep = scenario.params.estimator;
  benchmark::RegisterBenchmark("mask/entropy_mask_and_corners", [&](benchmark::State& st) {
    estimator::EntropyMaskTracker tracker(ep.entropy_mask.thermal, true);
    for (auto _ : st) {
      const estimator::EntropyMask m = tracker.Update(image);
      benchmark::DoNotOptimize(estimator::DetectCorners(image, m.PixelMask(image.size()), ep.corners, CameraId::kThermal));
    }
    MsPerIteration(st, "mask_and_corners_ms");
  })->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);
  benchmark::RegisterBenchmark("mask/entropy_mask_only", [&](benchmark::State& st) {
    estimator::EntropyMaskTracker tracker(ep.entropy_mask.thermal, true);
    for (auto _ : st) benchmark::DoNotOptimize(tracker.Update(image));
    MsPerIteration(st, "mask_ms");
  })->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);
  benchmark::RegisterBenchmark("mask/opencv_fast_alone", [&](benchmark::State& st) {
    const cv::Mat image8 = estimator::DetectionImage(image);
    std::vector<cv::KeyPoint> keypoints;
    for (auto _ : st) {
      cv::FAST(image8, keypoints, ep.corners.fast_threshold, true);
      benchmark::DoNotOptimize(keypoints.data());
    }
    MsPerIteration(st, "fast_ms");
  })->Unit(benchmark::kMillisecond)->Repetitions(7)->ReportAggregatesOnly(true);
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::ClearRegisteredBenchmarks();
  auto& f = reporter.figures;
  f["mask_over_fast"] = f["mask_ms"] / f["fast_ms"];
  f["mask_and_corners_over_fast"] = f["mask_and_corners_ms"] / f["fast_ms"];
  return Finish(reporter.figures, json_file);
}

int BenchCalibrate(const std::string& dataset, const std::string& camera, const std::string& target_file,
                   const std::string& json_file) {
  using namespace murk::calibration;
  const Target target = ReadTarget(target_file);
  std::vector<cv::Mat> images;
  for (const ImageFile& f : ListImages(dataset, camera)) {
    images.push_back(ReadGrey8(f.path));
    if (images.back().empty()) throw ConfigError(f.path + ": cannot read as an image");
  }
  std::vector<Detection> views;
  for (const cv::Mat& image : images) {
    Detection d = Detect(target, image);
    if (d.size() > 0) views.push_back(std::move(d));
  }
  if (views.size() < 3)
    throw ConfigError(dataset + ": the target found in " + std::to_string(views.size()) + " images, at least 3 needed");
  std::size_t corners = 0;
  for (const Detection& d : views) corners += d.size();
  const int width = images[0].cols, height = images[0].rows;

  std::size_t next = 0;
  benchmark::RegisterBenchmark("calibrate/detect_one_image", [&](benchmark::State& st) {
    for (auto _ : st) {
      benchmark::DoNotOptimize(Detect(target, images[next]));
      next = (next + 1) % images.size();
    }
    MsPerIteration(st, "detect_ms_per_image");
  })->Unit(benchmark::kMillisecond)->Iterations(static_cast<benchmark::IterationCount>(images.size()))->Repetitions(3)
      ->ReportAggregatesOnly(true);
  OpenCvCalibration start;
  benchmark::RegisterBenchmark("calibrate/opencv_start", [&](benchmark::State& st) {
    for (auto _ : st) start = CalibrateWithOpenCv(target, views, width, height);
    st.counters["opencv_start_s"] = benchmark::Counter(static_cast<double>(st.iterations()),
                                                       benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  })->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);
  benchmark::RegisterBenchmark("calibrate/ceres_solve", [&](benchmark::State& st) {
    RigProblem p;
    p.cameras = {start.camera};
    p.T_C0_C = {Eigen::Isometry3d::Identity()};
    p.T_C0_T = start.T_C_T;
    for (std::size_t f = 0; f < views.size(); ++f)
      for (std::size_t i = 0; i < views[f].size(); ++i)
        p.observations.push_back({static_cast<int>(f), 0, views[f].ids[i], views[f].uv[i]});
    for (auto _ : st) benchmark::DoNotOptimize(SolveRig(target, p));
    st.counters["ceres_solve_s"] = benchmark::Counter(static_cast<double>(st.iterations()),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  })->Unit(benchmark::kSecond)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::ClearRegisteredBenchmarks();
  auto& f = reporter.figures;
  f["images"] = static_cast<double>(images.size());
  f["views"] = static_cast<double>(views.size());
  f["corners"] = static_cast<double>(corners);
  f["calibrate_s"] = 1e-3 * f["detect_ms_per_image"] * static_cast<double>(images.size()) + f["opencv_start_s"] +
                     f["ceres_solve_s"];
  return Finish(reporter.figures, json_file);
}

namespace {

// A benchmark's figures: a JSON object of numbers, as Finish writes it.
std::map<std::string, double> ReadFigures(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw ConfigError(file + ": cannot read");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw ConfigError(file + ": not JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object()) throw ConfigError(file + ": expected a JSON object of figures, as murk bench --json writes");
  std::map<std::string, double> figures;
  for (const auto& [key, value] : j.items()) {
    if (!value.is_number()) throw ConfigError(file + ": " + key + ": expected a number");
    figures[key] = value.get<double>();
  }
  return figures;
}

// Rates are better higher; every other figure is a cost.
bool IsRate(const std::string& key) {
  return key == "real_time_factor" || (key.size() > 6 && key.compare(key.size() - 6, 6, "_per_s") == 0);
}

}  // namespace

int BenchCompare(const std::string& old_file, const std::string& new_file, double slower) {
  const std::map<std::string, double> a = ReadFigures(old_file), b = ReadFigures(new_file);
  std::vector<std::string> keys;
  for (const auto& [key, value] : a)
    if (b.count(key)) keys.push_back(key);
  if (keys.empty()) throw ConfigError(new_file + ": no figure in common with " + old_file);
  std::printf("%-28s %12s %12s %8s\n", "figure", "old", "new", "new/old");
  for (const std::string& key : keys) {
    const double o = a.at(key), n = b.at(key);
    const double ratio = o != 0.0 ? n / o : std::nan("");
    const double worse = IsRate(key) ? 1.0 / ratio : ratio;  // > 1: slower
    const char* verdict = key == "threads" || key == "sim_duration_s" || !std::isfinite(worse) ? ""
                          : worse > slower                                                  ? "  slower"
                          : worse < 1.0 / slower                                            ? "  faster"
                                                                                            : "";
    std::printf("%-28s %12.6g %12.6g %8.3f%s\n", key.c_str(), o, n, ratio, verdict);
  }
  for (const auto& [key, value] : a)
    if (!b.count(key)) std::printf("%-28s %12.6g %12s\n", key.c_str(), value, "(gone)");
  for (const auto& [key, value] : b)
    if (!a.count(key)) std::printf("%-28s %12s %12.6g\n", key.c_str(), "(new)", value);
  return 0;
}

}  // namespace murk::cli
