#include "scenarios/replay.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <map>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "controller/attitude_controller.h"
#include "estimator/filter_session.h"
#include "models/config.h"
#include "scenarios/estimator_files.h"
#include "scenarios/trajectory_metrics.h"
#include "sim/image_view.h"

namespace murk {
namespace fs = std::filesystem;
namespace {

// The truth at t: position linear, attitude slerped between the rows
// around it; nullopt outside the truth's span.
std::optional<drivers::GroundTruthSample> TruthAt(const std::vector<drivers::GroundTruthSample>& gt, std::int64_t t) {
  auto b = std::lower_bound(gt.begin(), gt.end(), t,
                            [](const drivers::GroundTruthSample& s, std::int64_t v) { return s.state.t_ns < v; });
  if (b == gt.end()) return std::nullopt;
  if (b->state.t_ns == t) return *b;
  if (b == gt.begin()) return std::nullopt;
  const auto a = b - 1;
  const double s = static_cast<double>(t - a->state.t_ns) / static_cast<double>(b->state.t_ns - a->state.t_ns);
  drivers::GroundTruthSample r = *a;
  r.state.t_ns = t;
  r.state.p_W_B = a->state.p_W_B + s * (b->state.p_W_B - a->state.p_W_B);
  r.state.q_W_B = a->state.q_W_B.slerp(s, b->state.q_W_B);
  r.gyro_bias = a->gyro_bias + s * (b->gyro_bias - a->gyro_bias);
  return r;
}

// The angle between two attitudes' gravity directions in B (R^T e_z).
double TiltBetweenDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Vector3d ga = a.conjugate() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d gb = b.conjugate() * Eigen::Vector3d::UnitZ();
  return std::atan2(ga.cross(gb).norm(), ga.dot(gb)) * 180.0 / M_PI;
}

// Sample frames for the report: every kFrameEvery_s of data, per camera,
// the image (kept until the filter has processed it) with the landmarks its
// update measured, each a square of the patch's extent on its coarsest
// level, and the camera's entropy mask then: frames/<camera>_<t>.png and
// mask_<camera>_<t>.png, t in seconds since the data's start.
class FrameSampler {
 public:
  static constexpr double kFrameEvery_s = 2.0;

  FrameSampler(fs::path folder, std::int64_t t0_ns, int patch_extent_px)
      : folder_(std::move(folder)), t0_ns_(t0_ns), half_(patch_extent_px / 2) {}

  /// Keeps the image while its camera's next sample is due: the filter may
  /// skip it, and the next one will do.  A kept image the filter has not
  /// processed within 1 s was skipped and is dropped.
  void Offer(const Image& image) {
    if (image.t_ns < next_ns_[image.camera]) return;
    for (auto it = kept_.begin(); it != kept_.end();)
      it = it->first.first == image.camera && it->first.second < image.t_ns - ToNanoseconds(1.0) ? kept_.erase(it)
                                                                                               : std::next(it);
    if (!made_folder_) made_folder_ = fs::create_directories(folder_) || fs::is_directory(folder_);
    kept_[{image.camera, image.t_ns}] = image;
  }
  /// Writes the kept image this report is of, if any, with `mask` (its
  /// camera's, now); the camera's next sample is due kFrameEvery_s later.
  void Report(const estimator::FrameReport& r, const cv::Mat& mask) {
    const auto it = kept_.find({r.camera, r.stamp_ns});
    if (it == kept_.end()) return;
    cv::Mat view;
    cv::cvtColor(sim::ViewOf(it->second), view, cv::COLOR_GRAY2BGR);
    for (const estimator::LandmarkPixel& l : r.landmarks) {
      const cv::Point c(static_cast<int>(std::lround(l.uv.x())), static_cast<int>(std::lround(l.uv.y())));
      cv::rectangle(view, c - cv::Point(half_, half_), c + cv::Point(half_, half_), cv::Scalar(0, 220, 0), 2);
    }
    WriteSampleFrame(folder_, r.camera, ToSeconds(r.stamp_ns - t0_ns_), view, mask);
    const std::int64_t next = r.stamp_ns + ToNanoseconds(kFrameEvery_s);
    next_ns_[r.camera] = next;
    for (auto k = kept_.begin(); k != kept_.end();)  // this camera's others kept meanwhile are not due
      k = k->first.first == r.camera && k->first.second < next ? kept_.erase(k) : std::next(k);
  }

 private:
  fs::path folder_;
  std::int64_t t0_ns_;
  int half_;
  bool made_folder_{false};
  std::map<CameraId, std::int64_t> next_ns_;
  std::map<std::pair<CameraId, std::int64_t>, Image> kept_;
};

// The estimated path's extent (max − min per axis), length and start-to-end
// distance: what a run without ground truth can say of its drift.
nlohmann::ordered_json PathJson(const Trajectory& path) {
  if (path.empty()) return nlohmann::ordered_json();
  Eigen::Vector3d lo = path.front().p, hi = path.front().p;
  double length = 0.0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    lo = lo.cwiseMin(path[i].p);
    hi = hi.cwiseMax(path[i].p);
    if (i > 0) length += (path[i].p - path[i - 1].p).norm();
  }
  const Eigen::Vector3d extent = hi - lo;
  return {{"extent_m", {extent.x(), extent.y(), extent.z()}},
          {"length_m", length},
          {"start_to_end_m", (path.back().p - path.front().p).norm()}};
}

nlohmann::ordered_json ImuNoiseJson(const ImuNoiseParams& n) {
  return {{"accelerometer_noise_density", n.accel_noise_density_m_s2_rthz},
          {"gyroscope_noise_density", n.gyro_noise_density_rad_s_rthz},
          {"accelerometer_random_walk", n.accel_random_walk_m_s3_rthz},
          {"gyroscope_random_walk", n.gyro_random_walk_rad_s2_rthz}};
}

}  // namespace

std::string RecordedSettingsFile(const std::string& dataset_path) {
  const fs::path p(dataset_path);
  const fs::path file = (fs::is_directory(p) ? p : p.parent_path()) / "estimator.yaml";
  return fs::is_regular_file(file) ? file.string() : "";
}

ReplayParams LoadReplayParams(const std::string& settings_file, const std::vector<std::string>& overrides) {
  ConfigDocument doc;
  if (settings_file.empty()) {
    doc.file = "--set";
    doc.root = YAML::Node(YAML::NodeType::Map);
  } else {
    doc = LoadConfigDocument(settings_file);
  }
  ApplyOverrides(doc, overrides);
  ReplayParams p;
  // A dataset murk did not record starts at rest (EuRoC's, a handheld
  // rig's): the standstill update holds it until it first moves.
  if (settings_file.empty()) p.estimator.ekf.zero_velocity.enabled = true;
  ConfigReader::Read(doc, p);
  return p;
}

namespace {

// The replay's sink: the run files, the sample frames and what metrics.json
// says of the run as it goes.
class ReplayFiles : public estimator::SessionSink {
 public:
  ReplayFiles(const fs::path& folder, const std::vector<drivers::GroundTruthSample>& gt, std::int64_t t0_ns,
              const estimator::PatchParams& patch)
      : gt_(gt),
        tum_(OpenForWriting(folder / "estimate.tum")),
        csv_(OpenForWriting(folder / "estimator.csv")),
        log_(OpenForWriting(folder / "estimator.log")),
        sampler_(folder / "frames", t0_ns, patch.size << patch.last_level) {
    WriteTumHeader(tum_.get());
    WriteEstimatorCsvHeader(csv_.get());
    for (const auto& s : gt) truth.push_back({ToSeconds(s.state.t_ns), s.state.p_W_B, s.state.q_W_B});
  }

  void OnMessage(const SensorMessage& message, const estimator::Ekf& ekf) override {
    if (const Image* im = std::get_if<Image>(&message)) {
      ++frames[static_cast<std::size_t>(IndexOf(im->camera))];
      if (ekf.initialized()) sampler_.Offer(*im);
    }
  }
  void OnEstimate(const Odometry& o, const estimator::Ekf&) override {
    WriteTumRow(tum_.get(), o.t_ns, o.p_W_B, o.q_W_B);
    estimate.push_back({ToSeconds(o.t_ns), o.p_W_B, o.q_W_B});
    if (const auto g = TruthAt(gt_, o.t_ns)) {
      max_error = std::max(max_error, (o.p_W_B - g->state.p_W_B).norm());
      if (estimate.size() == 1) gravity_error_deg = TiltBetweenDeg(o.q_W_B, g->state.q_W_B);
    }
  }
  void OnEvent(const estimator::FilterEvent& e) override {
    std::fprintf(log_.get(), "%.6f %s\n", ToSeconds(e.t_ns), e.text.c_str());
  }
  void OnReport(const estimator::FrameReport& r, const estimator::Ekf& ekf) override {
    double err = NAN, nees = NAN;
    if (const auto g = TruthAt(gt_, r.odometry.t_ns)) {
      err = (r.odometry.p_W_B - g->state.p_W_B).norm();
      nees = PositionNees(r.odometry.p_W_B, g->state.p_W_B, r.odometry.pose_covariance.topLeftCorner<3, 3>());
      if (std::isfinite(nees)) {
        nees_sum += nees;
        ++nees_count;
      }
    }
    update_ms.push_back(r.update_ms);
    WriteEstimatorCsvRow(csv_.get(), r, err, nees);
    sampler_.Report(r, ekf.MaskImage(r.camera));
  }

  // What metrics.json is made of.
  Trajectory estimate, truth;
  std::array<int, kCameraCount> frames{};
  std::vector<double> update_ms;
  double max_error{0.0}, gravity_error_deg{NAN}, nees_sum{0.0};
  int nees_count{0};

 private:
  const std::vector<drivers::GroundTruthSample>& gt_;
  File tum_, csv_, log_;
  FrameSampler sampler_;
};

// metrics.json of a replay (replay.h lists the keys).
nlohmann::ordered_json ReplayMetrics(const ReplayFiles& run, const estimator::Ekf& ekf,
                                     drivers::SensorSource& dataset, const std::string& source, std::int64_t t0_ns) {
  const auto& gt = dataset.ground_truth();
  const Trajectory& estimate = run.estimate;
  nlohmann::ordered_json m;
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
  m["source"] = source;
  m["start_stamp_ns"] = t0_ns;  // the data's first message: reset_events' t and the frames' names count from it
  m["status"] = ekf.initialized() ? "ok" : "not_initialized";
  m["cameras"] = {{"visible", dataset.camera_origin(CameraId::kVisible)},
                  {"thermal", dataset.camera_origin(CameraId::kThermal)}};
  m["frames_visible"] = run.frames[0];
  m["frames_thermal"] = run.frames[1];
  m["ground_truth"] = !gt.empty();
  double final_error = NAN, distance = 0.0, gyro_bias_error = NAN, ate = NAN;
  if (ekf.initialized() && !gt.empty() && !estimate.empty()) {
    const Odometry o = ekf.Estimate();
    if (const auto g = TruthAt(gt, o.t_ns)) {
      final_error = (o.p_W_B - g->state.p_W_B).norm();
      if (g->biases_known) gyro_bias_error = (ekf.state().b_g - g->gyro_bias).norm();
    }
    for (std::size_t k = 1; k < gt.size(); ++k)
      if (gt[k].state.t_ns >= ToNanoseconds(estimate.front().t_s) && gt[k].state.t_ns <= o.t_ns)
        distance += (gt[k].state.p_W_B - gt[k - 1].state.p_W_B).norm();
    ate = AbsoluteTrajectoryError(run.truth, estimate);
  }
  m["final_position_error_m"] = number(final_error);
  m["max_position_error_m"] = gt.empty() ? nlohmann::ordered_json() : number(run.max_error);
  m["ate_rmse_m"] = number(ate);
  m["distance_m"] = gt.empty() ? nlohmann::ordered_json() : number(distance);
  m["drift_percent"] = distance >= 1.0 ? number(100.0 * final_error / distance) : nlohmann::ordered_json();
  m["nees_position_mean"] = run.nees_count ? number(run.nees_sum / run.nees_count) : nlohmann::ordered_json();
  m["gravity_error_deg"] = number(run.gravity_error_deg);
  m["gyro_bias_error_rad_s"] = number(gyro_bias_error);
  const std::vector<double>& update_ms = run.update_ms;
  double ms = 0.0;
  for (double v : update_ms) ms += v;
  m["estimator_ms_per_frame_mean"] = update_ms.empty() ? nlohmann::ordered_json() : number(ms / update_ms.size());
  m["estimator_ms_p99"] = update_ms.empty() ? nlohmann::ordered_json() : number(Quantile(update_ms, 0.99));
  // The final online offset and its σ, of a camera that delivered frames.
  for (int c = 0; c < kCameraCount; ++c) {
    const int k = estimator::TimeOffsetIndex(c);
    const bool seen = ekf.initialized() && run.frames[static_cast<std::size_t>(c)] > 0;
    const std::string name = NameOf(kCameraIds[static_cast<std::size_t>(c)]);
    m["time_offset_ms_" + name] =
        seen ? number(1e3 * ekf.state().cameras[static_cast<std::size_t>(c)].time_offset_s) : nlohmann::ordered_json();
    m["time_offset_sigma_ms_" + name] = seen ? number(1e3 * std::sqrt(ekf.covariance()(k, k))) : nlohmann::ordered_json();
  }
  m["frames_skipped_late"] = ekf.skipped_late();
  m["features_inserted"] = ekf.inserted_total(0) + ekf.inserted_total(1);
  m["diverged"] = ekf.diverged();
  m["resets"] = ekf.resets();
  nlohmann::ordered_json resets = nlohmann::ordered_json::array();
  for (const estimator::ResetEvent& r : ekf.reset_events())
    resets.push_back({{"t", ToSeconds(r.t_ns - t0_ns)}, {"cause", r.cause}});
  m["reset_events"] = resets;
  m["reinitializations"] = ekf.reinitializations();
  m["path"] = PathJson(estimate);
  m["imu_noise_calibration"] = ImuNoiseJson(dataset.calibration().imu);
  m["imu_noise_at_rest"] = {{"accelerometer_noise_density", ekf.rest_noise().accel_m_s2_rthz},
                            {"gyroscope_noise_density", ekf.rest_noise().gyro_rad_s_rthz}};
  m["imu_noise_used"] = ImuNoiseJson(ekf.imu_noise());
  return m;
}

}  // namespace

nlohmann::ordered_json RunReplay(drivers::SensorSource& dataset, const std::string& source,
                                 const ReplayParams& params, const std::string& out_dir) {
  StagedFolder folder(out_dir, "--out");
  const fs::path& partial = folder.dir();
  const auto& gt = dataset.ground_truth();

  // The world frame: the truth's, the filter starting at the truth's
  // position and yaw at the first replayed message (a simulated flight's
  // take-off pose), else the start's.  Data from before the truth begins
  // is not replayed (EuRoC's truth often starts a second after the IMU).
  std::optional<SensorMessage> first = dataset.Next();
  while (first && !gt.empty() && StampOf(*first) < gt.front().state.t_ns) first = dataset.Next();
  if (!first) throw ConfigError(source + ": no sensor data" + (gt.empty() ? "" : " within the ground truth's time span"));
  Eigen::Vector3d start_p = Eigen::Vector3d::Zero();
  double start_yaw = 0.0;
  if (const auto g0 = TruthAt(gt, StampOf(*first))) {
    start_p = g0->state.p_W_B;
    start_yaw = controller::YawOf(g0->state.q_W_B);
  }
  // After a divergence reset, the in-motion re-initialisation a flight's
  // safety monitor asks for: the data go on moving.
  estimator::SessionOptions options;
  options.reinitialize_after_reset = true;
  estimator::FilterSession session(params.estimator, dataset.calibration().rig, dataset.calibration().imu, start_p,
                                   start_yaw, options);
  nlohmann::ordered_json m;
  {
    ReplayParams written = params;
    WriteText(partial / "config.yaml", YAML::Dump(ConfigWriter::Write(written)) + "\n");
    const std::int64_t t0_ns = StampOf(*first);
    ReplayFiles run(partial, gt, t0_ns, params.estimator.ekf.patch);
    session.AddSink(&run);
    for (std::optional<SensorMessage> msg = std::move(first); msg; msg = dataset.Next()) session.Push(std::move(*msg));
    WriteTracksCsv(partial / "tracks.csv", session.filter().TrackRecords());
    m = ReplayMetrics(run, session.filter(), dataset, source, t0_ns);
    WriteText(partial / "metrics.json", m.dump(2) + "\n");
  }
  folder.Commit();
  return m;
}

}  // namespace murk
