#include "harness/runner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <vector>

#include "controller/attitude_controller.h"
#include "drivers/euroc_recorder.h"
#include "drivers/recording.h"
#include "models/cpu_clock.h"
#include "models/geometry.h"
#include "models/serial_worker.h"
#include "harness/estimator_files.h"
#include "harness/estimator_run.h"
#include "harness/flight_loop.h"
#include "harness/replay.h"
#include "harness/trajectory_metrics.h"
#include "sim/image_view.h"

namespace murk {
namespace fs = std::filesystem;
namespace {

template <class T>
nlohmann::ordered_json OrNull(const std::optional<T>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

}  // namespace

double MaxExcursion(const controller::Trajectory& plan, const std::vector<Eigen::Vector3d>& flown) {
  // The plan as a polyline of 1 cm-ish steps (every 10 ms at ≤ 1 m/s), then
  // max over the flown points of the distance to the nearest segment.
  std::vector<Eigen::Vector3d> line;
  for (double t = 0.0; t < plan.duration_s(); t += 0.01) line.push_back(plan.Sample(t).p_W);
  line.push_back(plan.Sample(plan.duration_s()).p_W);
  double worst = 0.0;
  for (const Eigen::Vector3d& p : flown) {
    double best = (p - line.front()).norm();
    for (std::size_t i = 1; i < line.size(); ++i) {
      const Eigen::Vector3d d = line[i] - line[i - 1];
      const double s = d.squaredNorm() > 0 ? std::clamp((p - line[i - 1]).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
      best = std::min(best, (p - line[i - 1] - s * d).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

nlohmann::ordered_json CpuShares::PerSimSecond(double sim_s) const {
  const double k = sim_s > 0 ? 1.0 / sim_s : 0.0;
  return {{"visible_render", k * visible_render_s},     {"visible_formation", k * visible_formation_s},
          {"thermal_render", k * thermal_render_s},     {"thermal_formation", k * thermal_formation_s},
          {"estimator", k * estimator_s},               {"physics_control", k * physics_control_s},
          {"total", k * Total()}};
}

RunMetrics RunScenario(const Scenario& scenario, const std::string& out_dir,
                       const ProgressFn& progress, const FinishFn& finish, int threads) {
  const fs::path out(out_dir);
  StagedFolder::RefuseExisting(out_dir, "--out");  // before the models load
  if (threads < 1) throw ConfigError("--threads " + std::to_string(threads) + ": expected 1 or more");
  const bool closed_loop = scenario.params.control.state_source == StateSource::kEstimate;
  EstimateFeed feed;
  FlightLoop loop(scenario, threads, &feed);  // loads the models: a bad model throws before any file exists

  StagedFolder folder(out, "--out");
  const fs::path& partial = folder.dir();
  WriteText(partial / "config.yaml", EffectiveConfigYaml(scenario.params));
  File gt_csv = OpenForWriting(partial / "groundtruth.csv");
  File gt_tum = OpenForWriting(partial / "groundtruth.tum");
  File imu_csv = OpenForWriting(partial / "imu.csv");
  File control_csv = OpenForWriting(partial / "control.csv");
  drivers::WriteEurocGroundTruthHeader(gt_csv.get());
  WriteTumHeader(gt_tum.get());
  drivers::WriteEurocImuHeader(imu_csv.get());
  std::fputs(
      "#timestamp [ns],p_ref_x [m],p_ref_y [m],p_ref_z [m],p_x [m],p_y [m],p_z [m],"
      "roll_cmd [rad],pitch_cmd [rad],yaw_rate_cmd [rad s^-1],thrust_cmd [N],armed,"
      "p_seen_x [m],p_seen_y [m],p_seen_z [m],mode\n",
      control_csv.get());

  // Sample frames (with the filter's entropy masks) and the video: visible |
  // thermal, the regions the mask excludes tinted red, and a line with the
  // time, the estimate's error and the safety monitor's mode.
  const OutputParams& out_params = scenario.params.output;
  std::map<CameraId, std::int64_t> next_frame_ns;  // per camera
  if (out_params.frames_every_s > 0) fs::create_directories(partial / "frames");
  cv::VideoWriter video;
  cv::Size video_size;
  cv::Mat last_thermal_panel;
  controller::SafetyMode last_mode = controller::SafetyMode::kNominal;
  std::unique_ptr<EstimatorRun> estimator;
  auto write_media = [&](const sim::CameraFrame& f) {
    const cv::Mat view = sim::ViewOf(f.image);
    // The filter's latest mask of this camera (its processing lags the
    // delivery by estimator.ekf.max_image_delay_s: a frame or two older).
    const cv::Mat mask = estimator ? estimator->MaskImage(f.image.camera) : cv::Mat();
    std::int64_t& next = next_frame_ns[f.image.camera];
    if (out_params.frames_every_s > 0 && f.exposure_ns >= next) {
      // Named by the exposure: the scene at that time.
      WriteSampleFrame(partial / "frames", f.image.camera, ToSeconds(f.exposure_ns), view, mask);
      next += ToNanoseconds(out_params.frames_every_s);
    }
    if (!out_params.video) return;
    cv::Mat panel;
    cv::cvtColor(view, panel, cv::COLOR_GRAY2BGR);
    if (!mask.empty() && mask.size() == panel.size()) {
      cv::Mat red(panel.size(), panel.type(), cv::Scalar(0, 0, 255)), tinted;
      cv::addWeighted(panel, 0.65, red, 0.35, 0.0, tinted);
      tinted.copyTo(panel, mask == 0);
    }
    if (f.image.camera == CameraId::kThermal) {
      last_thermal_panel = panel;
      return;
    }
    const auto& thermal_k = scenario.params.sensors.thermal.intrinsics;
    if (last_thermal_panel.empty() && scenario.params.sensors.thermal.enabled)
      last_thermal_panel = cv::Mat::zeros(thermal_k.height, thermal_k.width, CV_8UC3);  // until its first frame
    if (!last_thermal_panel.empty()) {
      cv::Mat thermal;
      cv::resize(last_thermal_panel, thermal,
                 cv::Size(last_thermal_panel.cols * panel.rows / last_thermal_panel.rows, panel.rows));
      cv::hconcat(panel, thermal, panel);
    }
    char text[128];
    const double error_m = estimator ? estimator->latest_error_m() : std::nan("");
    if (std::isfinite(error_m))
      std::snprintf(text, sizeof text, "t %.2f s   estimate error %.3f m   %s", ToSeconds(f.exposure_ns), error_m,
                    controller::ToString(last_mode));
    else
      std::snprintf(text, sizeof text, "t %.2f s", ToSeconds(f.exposure_ns));
    cv::Mat strip(28, panel.cols, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::putText(strip, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    cv::vconcat(panel, strip, panel);
    if (!video.isOpened()) {
      video_size = panel.size();  // the first frame's (the thermal view may join later)
      video.open((partial / "video.mp4").string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                 scenario.params.sensors.visible.rate_hz, video_size);
    }
    if (panel.size() != video_size) cv::resize(cv::Mat(panel), panel, video_size);
    video.write(panel);
  };

  // The sensors as delivered (output.record): the IMU and the truth at
  // every tick (from the take-off state at t = 0) and every delivered
  // frame, with the believed calibration and the filter's settings.
  std::unique_ptr<drivers::SensorRecorder> recorder;
  if (!out_params.record.empty()) {
    // A flight without cameras records the IMU and the truth alone.
    RigCalibration rig = scenario.BelievedRig();
    if (!scenario.params.HasCameras()) rig.visible.enabled = rig.thermal.enabled = false;
    recorder = drivers::MakeRecorder(out_params.record, partial / "dataset", {rig, scenario.BelievedImu()});
    ReplayParams settings{scenario.params.estimator};
    WriteText(partial / "dataset" / "estimator.yaml", ToYamlText(ConfigWriter::Write(settings)));
  }
  auto record_step = [&](const StepEvents& ev) {
    if (!recorder) return;
    if (ev.groundtruth) recorder->AddGroundTruth(ev.groundtruth->Sample());
    if (ev.imu) recorder->Add(*ev.imu);
  };

  const auto& sensors = scenario.params.sensors;
  if (scenario.params.estimator.ekf.enabled && scenario.params.HasCameras() &&
      (sensors.visible.enabled || sensors.thermal.enabled))
    estimator = std::make_unique<EstimatorRun>(scenario, loop.world().State(), partial);

  RunMetrics metrics;
  metrics.threads = threads;
  double sum_sq_error = 0.0;
  std::int64_t error_count = 0;
  const bool mpc = scenario.params.control.controller == ControllerKind::kMpc;
  std::vector<double> mpc_ms;
  // The true path, for the excursion from the plan (every 0.1 s).
  std::vector<Eigen::Vector3d> flown;
  const std::int64_t excursion_every =
      std::max<std::int64_t>(1, std::llround(0.1 * scenario.params.world.physics_rate_hz));
  int fallbacks = 0;
  // The frames' side of the run (the filter, frame counts, sample frames and
  // video), on a thread of its own with more than one thread.
  CpuShares& cpu = metrics.cpu;
  auto count_and_record = [&](const std::vector<sim::CameraFrame>& frames) {
    for (const auto& frame : frames) {
      const bool visible = frame.image.camera == CameraId::kVisible;
      (visible ? metrics.visible_frames : metrics.thermal_frames) += 1;
      if (frame.image.frozen) ++metrics.thermal_frozen_frames;
      (visible ? cpu.visible_render_s : cpu.thermal_render_s) += 1e-3 * frame.render_cpu_ms;
      (visible ? cpu.visible_formation_s : cpu.thermal_formation_s) += 1e-3 * frame.formation_cpu_ms;
      write_media(frame);
      if (recorder) recorder->Add(frame.image);
    }
  };
  auto consume_step = [&](StepEvents& ev) {
    std::vector<sim::CameraFrame> frames;
    if (estimator) {
      frames = estimator->OnStep(ev);
    } else {
      ev.AwaitFrames();
      frames = std::move(ev.frames);
    }
    // The filter changes only with an IMU sample (or a re-initialisation).
    if (closed_loop)
      feed.Publish(ev.step, ev.imu || ev.reinitialize_filter ? std::optional(estimator->Snapshot()) : std::nullopt);
    if (ev.control) last_mode = ev.control->mode;
    record_step(ev);
    count_and_record(frames);
  };
  auto consume = [&](StepEvents& ev) {
    try {
      consume_step(ev);
    } catch (...) {
      feed.Stop();  // the physics must not wait for a snapshot that never comes
      throw;
    }
  };
  constexpr std::size_t kMaxQueuedSteps = 2000;  // how far the physics may run ahead of it
  SerialWorker consumer(threads > 1, kMaxQueuedSteps);
  const auto wall_start = std::chrono::steady_clock::now();
  const double loop_cpu_start_ms = ThreadCpuMs();
  try {
    while (!loop.done()) {
      StepEvents ev = loop.Step(false);
      for (const controller::SafetyEvent& e : ev.safety)
        metrics.safety_events.push_back({ToSeconds(e.t_ns), e.cause, e.action});
      if (ev.control) {
        const ControlTick& c = *ev.control;
        if (ev.step % excursion_every == 0) flown.push_back(c.truth.p_W_B);
        if (c.armed) {
          sum_sq_error += (c.reference.p_W - c.truth.p_W_B).squaredNorm();
          ++error_count;
          if (mpc) mpc_ms.push_back(c.controller_cpu_ms);
          if (c.clearance_m)
            metrics.min_clearance_m = std::min(metrics.min_clearance_m.value_or(*c.clearance_m), *c.clearance_m);
          fallbacks += c.mpc_fallback ? 1 : 0;
        }
        const Eigen::Vector3d& r = c.reference.p_W;
        const Eigen::Vector3d& p = c.truth.p_W_B;
        const Eigen::Vector3d& s = c.state.p_W_B;
        std::fprintf(control_csv.get(),
                     "%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%.9g,%.9g,%.9g,%s\n",
                     static_cast<long long>(c.truth.t_ns), r.x(), r.y(), r.z(), p.x(), p.y(), p.z(),
                     c.command.roll_rad, c.command.pitch_rad, c.command.yaw_rate_rad_s,
                     c.command.thrust_N, c.armed ? 1 : 0, s.x(), s.y(), s.z(), controller::ToString(c.mode));
      }
      if (ev.groundtruth) {
        const VehicleState& s = ev.groundtruth->truth.state;
        drivers::WriteEurocGroundTruthRow(gt_csv.get(), ev.groundtruth->Sample());
        WriteTumRow(gt_tum.get(), s.t_ns, s.p_W_B, s.q_W_B);
        metrics.max_tilt_deg =
            std::max(metrics.max_tilt_deg, Degrees(TiltOf(s.q_W_B)));
      }
      if (ev.imu) {
        const ImuSample& m = *ev.imu;
        drivers::WriteEurocImuRow(imu_csv.get(), m);
        if (progress && m.t_ns % 50'000'000 == 0)
          progress(ToSeconds(loop.time_ns()), ToSeconds(loop.end_ns()),
                   estimator ? estimator->latest_error_m() : std::nan(""));
      }
      // std::function wants a copyable task: the step (move-only futures) rides in a shared_ptr.
      consumer.Post([&consume, step = std::make_shared<StepEvents>(std::move(ev))] { consume(*step); });
    }
  } catch (const std::exception& e) {
    metrics.status = e.what();
  }
  cpu.physics_control_s = 1e-3 * (ThreadCpuMs() - loop_cpu_start_ms);
  try {
    consumer.Finish();
  } catch (const std::exception& e) {
    if (metrics.status == "ok") metrics.status = e.what();
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  metrics.tracking_rmse_m = error_count ? std::sqrt(sum_sq_error / error_count) : 0.0;
  metrics.final_tilt_deg = Degrees(TiltOf(loop.world().State().q_W_B));
  metrics.landed = loop.landed();
  if (loop.emergency_landed() && metrics.status == "ok") metrics.status = "emergency_landing";
  metrics.max_excursion_m = MaxExcursion(loop.trajectory(), flown);
  metrics.sim_duration_s = ToSeconds(loop.time_ns());
  metrics.wall_time_s = wall;
  metrics.real_time_factor = wall > 0 ? metrics.sim_duration_s / wall : 0.0;
  metrics.collisions = loop.collisions();
  if (const auto& plan = loop.plan()) {
    metrics.plan_time_s = plan->plan_time_s;
    metrics.plan_first_solution_s = plan->first_solution_s;
    metrics.path_length_m = plan->path_length_m;
    metrics.grid_path_length_m = plan->grid_path_length_m;
    metrics.path_length_ratio = plan->path_length_ratio;
  }
  if (mpc && !mpc_ms.empty()) {
    double total_ms = 0.0;
    for (double v : mpc_ms) total_ms += v;
    const double flown_s = static_cast<double>(mpc_ms.size()) / scenario.params.control.rate_hz;
    metrics.mpc_ms_p99 = Quantile(mpc_ms, 0.99);
    metrics.mpc_cpu_fraction = 1e-3 * total_ms / flown_s;
    metrics.mpc_fallbacks = fallbacks;
  }

  if (estimator) {
    count_and_record(estimator->Drain());
    metrics.estimator = estimator->Finish();
  }
  if (metrics.estimator) cpu.estimator_s = metrics.estimator->estimator_cpu_s;
  if (threads == 1) cpu.physics_control_s -= cpu.Cameras() + cpu.estimator_s;  // all on this thread
  nlohmann::ordered_json j = {
      {"scenario", scenario.params.name},
      {"seed", scenario.params.seed},
      {"status", metrics.status},
      {"state_source", NameOfValue(scenario.params.control.state_source)},
      {"tracking_rmse_m", metrics.tracking_rmse_m},
      {"max_tilt_deg", metrics.max_tilt_deg},
      {"final_tilt_deg", metrics.final_tilt_deg},
      {"landed", metrics.landed},
      {"visible_frames", metrics.visible_frames},
      {"thermal_frames", metrics.thermal_frames},
      {"thermal_frozen_frames", metrics.thermal_frozen_frames},
      {"sim_duration_s", metrics.sim_duration_s},
      {"wall_time_s", metrics.wall_time_s},
      {"real_time_factor", metrics.real_time_factor},
      {"mpc_ms_p99", OrNull(metrics.mpc_ms_p99)},
      {"mpc_cpu_fraction", OrNull(metrics.mpc_cpu_fraction)},
      {"mpc_fallbacks", OrNull(metrics.mpc_fallbacks)},
      {"min_clearance_m", OrNull(metrics.min_clearance_m)},
      {"collisions", metrics.collisions},
      {"max_excursion_m", metrics.max_excursion_m},
      {"plan_time_s", OrNull(metrics.plan_time_s)},
      {"plan_first_solution_s", OrNull(metrics.plan_first_solution_s)},
      {"path_length_m", OrNull(metrics.path_length_m)},
      {"grid_path_length_m", OrNull(metrics.grid_path_length_m)},
      {"path_length_ratio", OrNull(metrics.path_length_ratio)},
      {"threads", threads},
      {"cpu_s_per_sim_s", metrics.cpu.PerSimSecond(metrics.sim_duration_s)},
  };
  if (metrics.estimator) j.update(metrics.estimator->ToJson());
  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  for (const SafetyRecord& e : metrics.safety_events)
    events.push_back({{"time_s", e.time_s}, {"cause", e.cause}, {"action", e.action}});
  j["safety_events"] = events;
  if (recorder) recorder->Finish();
  WriteText(partial / "metrics.json", j.dump(2) + "\n");
  gt_csv.reset();
  gt_tum.reset();
  imu_csv.reset();
  control_csv.reset();
  video.release();
  if (finish) finish(partial.string());
  folder.Commit();
  return metrics;
}

}  // namespace murk
