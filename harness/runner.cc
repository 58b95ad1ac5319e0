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
#include <stdexcept>
#include <vector>

#include "controller/attitude_controller.h"
#include "drivers/euroc_recorder.h"
#include "drivers/recording.h"
#include "models/cpu_clock.h"
#include "models/geometry.h"
#include "models/quantile.h"
#include "models/serial_worker.h"
#include "harness/estimator_files.h"
#include "harness/estimator_run.h"
#include "harness/flight_loop.h"
#include "harness/replay.h"
#include "harness/trajectory_metrics.h"
#include "harness/video_file.h"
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

namespace {

// The flight's own files: the truth (EuRoC and TUM), the IMU as measured
// and the control loop's reference, state and command.
class FlightFiles {
 public:
  explicit FlightFiles(const fs::path& dir)
      : gt_csv_(OpenForWriting(dir / "groundtruth.csv")),
        gt_tum_(OpenForWriting(dir / "groundtruth.tum")),
        imu_csv_(OpenForWriting(dir / "imu.csv")),
        control_csv_(OpenForWriting(dir / "control.csv")) {
    drivers::WriteEurocGroundTruthHeader(gt_csv_.get());
    WriteTumHeader(gt_tum_.get());
    drivers::WriteEurocImuHeader(imu_csv_.get());
    std::fputs(
        "#timestamp [ns],p_ref_x [m],p_ref_y [m],p_ref_z [m],p_x [m],p_y [m],p_z [m],"
        "roll_cmd [rad],pitch_cmd [rad],yaw_rate_cmd [rad s^-1],thrust_cmd [N],armed,"
        "p_seen_x [m],p_seen_y [m],p_seen_z [m],mode\n",
        control_csv_.get());
  }

  void Write(const ControlTick& c) {
    const Eigen::Vector3d& r = c.reference.p_W;
    const Eigen::Vector3d& p = c.truth.p_W_B;
    const Eigen::Vector3d& s = c.state.p_W_B;
    std::fprintf(control_csv_.get(), "%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%.9g,%.9g,%.9g,%s\n",
                 static_cast<long long>(c.truth.t_ns), r.x(), r.y(), r.z(), p.x(), p.y(), p.z(), c.command.roll_rad,
                 c.command.pitch_rad, c.command.yaw_rate_rad_s, c.command.thrust_N, c.armed ? 1 : 0, s.x(), s.y(),
                 s.z(), controller::ToString(c.mode));
  }
  void Write(const GroundTruthRow& g) {
    const VehicleState& s = g.truth.state;
    drivers::WriteEurocGroundTruthRow(gt_csv_.get(), g.Sample(), drivers::kRunFolderDigits);
    WriteTumRow(gt_tum_.get(), s.t_ns, s.p_W_B, s.q_W_B);
  }
  void Write(const ImuSample& m) { drivers::WriteEurocImuRow(imu_csv_.get(), m, drivers::kRunFolderDigits); }
  void Close() {
    gt_csv_.reset();
    gt_tum_.reset();
    imu_csv_.reset();
    control_csv_.reset();
  }

 private:
  File gt_csv_, gt_tum_, imu_csv_, control_csv_;
};

// Sample frames (with the filter's entropy masks) and the video: visible |
// thermal, the regions the mask excludes tinted red, and a line with the
// time, the estimate's error and the safety monitor's mode.  The video is
// composed and encoded on a lane of its own (with more than one thread),
// off the frame consumer that feeds the filter; H.264 in MP4, which
// browsers play (harness/video_file.h).
class RunMedia {
 public:
  RunMedia(const Scenario& scenario, const fs::path& dir, bool concurrent)
      : scenario_(scenario), dir_(dir), video_lane_(concurrent, kMaxQueuedFrames) {
    if (params().frames_every_s > 0) fs::create_directories(dir / "frames");
  }

  /// `estimator` (may be null) gives the mask and the error; `mode` is the
  /// monitor's latest.
  void Write(const sim::CameraFrame& f, const EstimatorRun* estimator, controller::SafetyMode mode) {
    const cv::Mat view = sim::ViewOf(f.image);
    // The filter's latest mask of this camera (its processing lags the
    // delivery by estimator.ekf.max_image_delay_s: a frame or two older).
    const cv::Mat mask = estimator ? estimator->MaskImage(f.image.camera) : cv::Mat();
    std::int64_t& next = next_frame_ns_[f.image.camera];
    if (params().frames_every_s > 0 && f.exposure_ns >= next) {
      // Named by the exposure: the scene at that time.
      WriteSampleFrame(dir_ / "frames", f.image.camera, ToSeconds(f.exposure_ns), view, mask);
      next += ToNanoseconds(params().frames_every_s);
    }
    if (!params().video) return;
    if (f.image.camera == CameraId::kThermal) {  // shown beside the next visible frame
      thermal_view_ = view.clone();
      thermal_mask_ = mask.clone();
      return;
    }
    // A video frame every 1/video_rate_hz: the visible frame that opens the
    // interval, with the latest thermal one.
    if (f.exposure_ns < next_video_ns_) return;
    const std::int64_t period_ns = ToNanoseconds(1.0 / params().video_rate_hz);
    while (next_video_ns_ <= f.exposure_ns) next_video_ns_ += period_ns;
    const double error_m = estimator ? estimator->latest_error_m() : std::nan("");
    video_lane_.Post([this, view = view.clone(), mask = mask.clone(), thermal = thermal_view_,
                      thermal_mask = thermal_mask_, t_ns = f.exposure_ns, error_m, mode] {
      Encode(view, mask, thermal, thermal_mask, t_ns, error_m, mode);
    });
  }
  /// Encodes what is queued and closes the video.
  void Close() {
    video_lane_.Finish();
    if (video_) video_->Close();
  }

 private:
  static constexpr std::size_t kMaxQueuedFrames = 64;  // then the consumer waits for the encoder

  const OutputParams& params() const { return scenario_.params.output; }

  void Encode(const cv::Mat& view, const cv::Mat& mask, const cv::Mat& thermal, const cv::Mat& thermal_mask,
              std::int64_t t_ns, double error_m, controller::SafetyMode mode) {
    cv::Mat panel = Tinted(view, mask);
    const auto& k = scenario_.params.sensors.thermal;
    cv::Mat thermal_panel = thermal.empty() ? cv::Mat() : Tinted(thermal, thermal_mask);
    if (thermal_panel.empty() && k.enabled)  // until its first frame
      thermal_panel = cv::Mat::zeros(k.intrinsics.height, k.intrinsics.width, CV_8UC3);
    if (!thermal_panel.empty()) {
      cv::Mat scaled;
      cv::resize(thermal_panel, scaled, cv::Size(thermal_panel.cols * panel.rows / thermal_panel.rows, panel.rows));
      cv::hconcat(panel, scaled, panel);
    }
    if (params().video_scale < 1.0)
      cv::resize(cv::Mat(panel), panel, cv::Size(), params().video_scale, params().video_scale, cv::INTER_AREA);
    cv::vconcat(panel, StatusStrip(panel.cols, t_ns, error_m, mode), panel);
    if (!video_) {
      video_size_ = panel.size();  // the first frame's (the thermal view may join later)
      const double fps = std::min(params().video_rate_hz, scenario_.params.sensors.visible.rate_hz);
      video_ = std::make_unique<VideoFile>((dir_ / "video.mp4").string(), fps, video_size_);
    }
    if (panel.size() != video_size_) cv::resize(cv::Mat(panel), panel, video_size_);
    video_->Write(panel);
  }

  // The view in colour, where the mask excludes tinted red.
  static cv::Mat Tinted(const cv::Mat& view, const cv::Mat& mask) {
    cv::Mat panel;
    cv::cvtColor(view, panel, cv::COLOR_GRAY2BGR);
    if (!mask.empty() && mask.size() == panel.size()) {
      cv::Mat red(panel.size(), panel.type(), cv::Scalar(0, 0, 255)), tinted;
      cv::addWeighted(panel, 0.65, red, 0.35, 0.0, tinted);
      tinted.copyTo(panel, mask == 0);
    }
    return panel;
  }

  static cv::Mat StatusStrip(int width, std::int64_t t_ns, double error_m, controller::SafetyMode mode) {
    char text[128];
    if (std::isfinite(error_m))
      std::snprintf(text, sizeof text, "t %.2f s   estimate error %.3f m   %s", ToSeconds(t_ns), error_m,
                    controller::ToString(mode));
    else
      std::snprintf(text, sizeof text, "t %.2f s", ToSeconds(t_ns));
    cv::Mat strip(28, width, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::putText(strip, text, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
    return strip;
  }

  const Scenario& scenario_;
  fs::path dir_;
  std::map<CameraId, std::int64_t> next_frame_ns_;  // per camera
  std::int64_t next_video_ns_{0};                   // the next video frame's exposure
  cv::Mat thermal_view_, thermal_mask_;             // the latest thermal frame
  // Touched only by the lane's tasks:
  std::unique_ptr<VideoFile> video_;
  cv::Size video_size_;
  SerialWorker video_lane_;  // last: it finishes its tasks before the members above go
};

// The sensors as delivered (output.record): the IMU and the truth at every
// tick (from the take-off state at t = 0) and every delivered frame, with
// the believed calibration and the filter's settings.  Null without
// output.record.
std::unique_ptr<drivers::SensorRecorder> MakeFlightRecorder(const Scenario& scenario, const fs::path& dir) {
  const OutputParams& out = scenario.params.output;
  if (out.record.empty()) return nullptr;
  // A flight without cameras records the IMU and the truth alone.
  RigCalibration rig = scenario.BelievedRig();
  if (!scenario.params.HasCameras()) rig.visible.enabled = rig.thermal.enabled = false;
  auto recorder = drivers::MakeRecorder(out.record, dir / "dataset", {rig, scenario.BelievedImu()});
  ReplayParams settings{scenario.params.estimator};
  WriteText(dir / "dataset" / "estimator.yaml", ToYamlText(ConfigWriter::Write(settings)));
  return recorder;
}

// The flight's figures gathered on the stepping thread: tracking error,
// tilt, the MPC's cost, clearance and the true path for the excursion.
class FlightStats {
 public:
  explicit FlightStats(const Scenario& scenario)
      : mpc_(scenario.params.control.controller == ControllerKind::kMpc),
        control_rate_hz_(scenario.params.control.rate_hz),
        excursion_every_(std::max<std::int64_t>(1, std::llround(0.1 * scenario.params.world.physics_rate_hz))) {}

  void Add(std::int64_t step, const ControlTick& c, RunMetrics& m) {
    if (step % excursion_every_ == 0) flown_.push_back(c.truth.p_W_B);  // every 0.1 s
    if (!c.armed) return;
    sum_sq_error_ += (c.reference.p_W - c.truth.p_W_B).squaredNorm();
    ++error_count_;
    if (mpc_) mpc_ms_.push_back(c.controller_cpu_ms);
    if (c.clearance_m) m.min_clearance_m = std::min(m.min_clearance_m.value_or(*c.clearance_m), *c.clearance_m);
    fallbacks_ += c.mpc_fallback ? 1 : 0;
  }
  void Add(const GroundTruthRow& g, RunMetrics& m) {
    m.max_tilt_deg = std::max(m.max_tilt_deg, Degrees(TiltOf(g.truth.state.q_W_B)));
  }

  /// The figures of the finished flight into `m`.
  void Finish(const FlightLoop& loop, RunMetrics& m) const {
    m.tracking_rmse_m = error_count_ ? std::sqrt(sum_sq_error_ / error_count_) : 0.0;
    m.final_tilt_deg = Degrees(TiltOf(loop.world().State().q_W_B));
    m.landed = loop.landed();
    if (loop.emergency_landed() && m.status == "ok") m.status = "emergency_landing";
    m.max_excursion_m = MaxExcursion(loop.trajectory(), flown_);
    m.sim_duration_s = ToSeconds(loop.time_ns());
    m.collisions = loop.collisions();
    if (const auto& plan = loop.plan()) {
      m.plan_time_s = plan->plan_time_s;
      m.plan_first_solution_s = plan->first_solution_s;
      m.path_length_m = plan->path_length_m;
      m.grid_path_length_m = plan->grid_path_length_m;
      m.path_length_ratio = plan->path_length_ratio;
    }
    if (mpc_ && !mpc_ms_.empty()) {
      double total_ms = 0.0;
      for (double v : mpc_ms_) total_ms += v;
      const double flown_s = static_cast<double>(mpc_ms_.size()) / control_rate_hz_;
      m.mpc_ms_p99 = Quantile(mpc_ms_, 0.99);
      m.mpc_cpu_fraction = 1e-3 * total_ms / flown_s;
      m.mpc_fallbacks = fallbacks_;
    }
  }

 private:
  bool mpc_;
  double control_rate_hz_;
  std::int64_t excursion_every_;
  double sum_sq_error_{0.0};
  std::int64_t error_count_{0};
  std::vector<double> mpc_ms_;
  std::vector<Eigen::Vector3d> flown_;
  int fallbacks_{0};
};

nlohmann::ordered_json MetricsJson(const Scenario& scenario, const RunMetrics& metrics) {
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
      {"threads", metrics.threads},
      {"cpu_s_per_sim_s", metrics.cpu.PerSimSecond(metrics.sim_duration_s)},
  };
  if (metrics.estimator) j.update(metrics.estimator->ToJson());
  nlohmann::ordered_json events = nlohmann::ordered_json::array();
  for (const SafetyRecord& e : metrics.safety_events)
    events.push_back({{"time_s", e.time_s}, {"cause", e.cause}, {"action", e.action}});
  j["safety_events"] = events;
  return j;
}

// The frames' side of the run: the filter, the estimate feed, frame counts,
// sample frames, video and the recording.  It runs on the consumer (a
// thread of its own with more than one thread).
class FrameSide {
 public:
  FrameSide(const Scenario& scenario, const FlightLoop& loop, const fs::path& dir, bool concurrent,
            EstimateFeed* feed, RunMetrics* metrics)
      : closed_loop_(scenario.params.control.state_source == StateSource::kEstimate),
        feed_(feed),
        metrics_(metrics),
        media_(scenario, dir, concurrent),
        recorder_(MakeFlightRecorder(scenario, dir)) {
    const auto& sensors = scenario.params.sensors;
    if (scenario.params.estimator.ekf.enabled && scenario.params.HasCameras() &&
        (sensors.visible.enabled || sensors.thermal.enabled))
      estimator_ = std::make_unique<EstimatorRun>(scenario, loop.world().State(), dir);
  }

  void Consume(StepEvents& ev) {
    try {
      ConsumeStep(ev);
    } catch (...) {
      feed_->Stop();  // the physics must not wait for a snapshot that never comes
      throw;
    }
  }
  /// The filter's last frames and scores, the recording and the video
  /// closed (after the consumer has finished).
  void Finish() {
    if (estimator_) {
      CountAndRecord(estimator_->Drain());
      metrics_->estimator = estimator_->Finish();
    }
    if (recorder_) recorder_->Finish();
    try {
      media_.Close();
    } catch (const std::exception& e) {
      if (metrics_->status == "ok") metrics_->status = e.what();
    }
  }
  double latest_error_m() const { return estimator_ ? estimator_->latest_error_m() : std::nan(""); }

 private:
  void ConsumeStep(StepEvents& ev) {
    std::vector<sim::CameraFrame> frames;
    if (estimator_) {
      frames = estimator_->OnStep(ev);
    } else {
      ev.AwaitFrames();
      frames = std::move(ev.frames);
    }
    // The filter changes only with an IMU sample (or a re-initialisation).
    if (closed_loop_)
      feed_->Publish(ev.step, ev.imu || ev.reinitialize_filter ? std::optional(estimator_->Snapshot()) : std::nullopt);
    if (ev.control) last_mode_ = ev.control->mode;
    if (recorder_ && ev.groundtruth) recorder_->AddGroundTruth(ev.groundtruth->Sample());
    if (recorder_ && ev.imu) recorder_->Add(*ev.imu);
    CountAndRecord(frames);
  }

  void CountAndRecord(const std::vector<sim::CameraFrame>& frames) {
    CpuShares& cpu = metrics_->cpu;
    for (const auto& frame : frames) {
      const bool visible = frame.image.camera == CameraId::kVisible;
      (visible ? metrics_->visible_frames : metrics_->thermal_frames) += 1;
      if (frame.image.frozen) ++metrics_->thermal_frozen_frames;
      (visible ? cpu.visible_render_s : cpu.thermal_render_s) += 1e-3 * frame.render_cpu_ms;
      (visible ? cpu.visible_formation_s : cpu.thermal_formation_s) += 1e-3 * frame.formation_cpu_ms;
      media_.Write(frame, estimator_.get(), last_mode_);
      if (recorder_) recorder_->Add(frame.image);
    }
  }

  bool closed_loop_;
  EstimateFeed* feed_;
  RunMetrics* metrics_;
  RunMedia media_;
  std::unique_ptr<drivers::SensorRecorder> recorder_;
  std::unique_ptr<EstimatorRun> estimator_;
  controller::SafetyMode last_mode_{controller::SafetyMode::kNominal};
};

}  // namespace

RunMetrics RunScenario(const Scenario& scenario, const std::string& out_dir,
                       const ProgressFn& progress, const FinishFn& finish, int threads) {
  StagedFolder::RefuseExisting(out_dir, "--out");  // before the models load
  if (threads < 1) throw ConfigError("--threads " + std::to_string(threads) + ": expected 1 or more");
  EstimateFeed feed;
  FlightLoop loop(scenario, threads, &feed);  // loads the models: a bad model throws before any file exists

  StagedFolder folder(fs::path(out_dir), "--out");
  const fs::path& partial = folder.dir();
  WriteText(partial / "config.yaml", EffectiveConfigYaml(scenario.params));
  FlightFiles files(partial);
  RunMetrics metrics;
  metrics.threads = threads;
  FrameSide frames(scenario, loop, partial, threads > 1, &feed, &metrics);
  FlightStats stats(scenario);

  constexpr std::size_t kMaxQueuedSteps = 2000;  // how far the physics may run ahead of the consumer
  SerialWorker consumer(threads > 1, kMaxQueuedSteps);
  const auto wall_start = std::chrono::steady_clock::now();
  const double loop_cpu_start_ms = ThreadCpuMs();
  try {
    while (!loop.done()) {
      StepEvents ev = loop.Step(false);
      for (const controller::SafetyEvent& e : ev.safety)
        metrics.safety_events.push_back({ToSeconds(e.t_ns), e.cause, e.action});
      if (ev.control) {
        stats.Add(ev.step, *ev.control, metrics);
        files.Write(*ev.control);
      }
      if (ev.groundtruth) {
        files.Write(*ev.groundtruth);
        stats.Add(*ev.groundtruth, metrics);
      }
      if (ev.imu) {
        files.Write(*ev.imu);
        if (progress && ev.imu->t_ns % 50'000'000 == 0)
          progress(ToSeconds(loop.time_ns()), ToSeconds(loop.end_ns()), frames.latest_error_m());
      }
      // std::function wants a copyable task: the step (move-only futures) rides in a shared_ptr.
      consumer.Post([&frames, step = std::make_shared<StepEvents>(std::move(ev))] { frames.Consume(*step); });
    }
  } catch (const std::exception& e) {
    metrics.status = e.what();
  }
  CpuShares& cpu = metrics.cpu;
  cpu.physics_control_s = 1e-3 * (ThreadCpuMs() - loop_cpu_start_ms);
  try {
    consumer.Finish();
  } catch (const std::exception& e) {
    if (metrics.status == "ok") metrics.status = e.what();
  }
  metrics.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  stats.Finish(loop, metrics);
  metrics.real_time_factor = metrics.wall_time_s > 0 ? metrics.sim_duration_s / metrics.wall_time_s : 0.0;

  frames.Finish();
  if (metrics.estimator) cpu.estimator_s = metrics.estimator->estimator_cpu_s;
  if (threads == 1) cpu.physics_control_s -= cpu.Cameras() + cpu.estimator_s;  // all on this thread
  WriteText(partial / "metrics.json", MetricsJson(scenario, metrics).dump(2) + "\n");
  files.Close();
  if (finish) finish(partial.string());
  folder.Commit();
  return metrics;
}

}  // namespace murk
