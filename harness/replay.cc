#include "harness/replay.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <map>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "estimator/filter_session.h"
#include "models/config.h"
#include "models/geometry.h"
#include "harness/estimator_files.h"
#include "harness/estimator_score.h"
#include "harness/trajectory_metrics.h"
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
  return TruthBetween(*(b - 1), *b, t);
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

// The sample frames of the report, as a session sink.
class SampleFrames : public estimator::SessionSink {
 public:
  SampleFrames(const fs::path& folder, std::int64_t t0_ns, const estimator::PatchParams& patch)
      : sampler_(folder / "frames", t0_ns, patch.size << patch.last_level) {}
  void OnMessage(const SensorMessage& message, const estimator::Ekf& ekf) override {
    if (const Image* im = std::get_if<Image>(&message); im && ekf.initialized()) sampler_.Offer(*im);
  }
  void OnReport(const estimator::FrameReport& r, const estimator::Ekf& ekf) override {
    sampler_.Report(r, ekf.MaskImage(r.camera));
  }

 private:
  FrameSampler sampler_;
};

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
    start_yaw = YawOf(g0->state.q_W_B);
  }
  nlohmann::ordered_json m;
  {
    ReplayParams written = params;
    WriteText(partial / "config.yaml", YAML::Dump(ConfigWriter::Write(written)) + "\n");
    const std::int64_t t0_ns = StampOf(*first);
    EstimatorScore score(gt.empty() ? EstimatorScore::TruthLookup() : [&gt](std::int64_t t) { return TruthAt(gt, t); },
                         t0_ns);
    for (const drivers::GroundTruthSample& g : gt) score.AddTruth(g.state);
    EstimatorFiles files(partial, score);
    SampleFrames frames(partial, t0_ns, params.estimator.ekf.patch);
    // After a divergence reset, the in-motion re-initialisation a flight's
    // safety monitor asks for: the data go on moving.  (After its sinks, so
    // that they outlive it.)
    estimator::SessionOptions options;
    options.reinitialize_after_reset = true;
    estimator::FilterSession session(params.estimator, dataset.calibration().rig, dataset.calibration().imu, start_p,
                                     start_yaw, options);
    for (estimator::SessionSink* sink : std::initializer_list<estimator::SessionSink*>{&score, &files, &frames})
      session.AddSink(sink);
    for (std::optional<SensorMessage> msg = std::move(first); msg; msg = dataset.Next()) session.Push(std::move(*msg));
    files.Close();
    const std::vector<double> tracks = WriteTracksCsv(partial / "tracks.csv", session.filter().TrackRecords());
    const EstimatorMetrics e = score.Finish(session, dataset.calibration().imu, tracks);
    m["source"] = source;
    m["start_stamp_ns"] = t0_ns;  // the data's first message: reset_events' t and the frames' names count from it
    m["status"] = session.filter().initialized() ? "ok" : "not_initialized";
    m["cameras"] = {{"visible", dataset.camera_origin(CameraId::kVisible)},
                    {"thermal", dataset.camera_origin(CameraId::kThermal)}};
    m["ground_truth"] = !gt.empty();
    m.update(e.ToJson());
    WriteText(partial / "metrics.json", m.dump(2) + "\n");
  }
  folder.Commit();
  return m;
}

}  // namespace murk
