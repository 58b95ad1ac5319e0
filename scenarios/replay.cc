#include "scenarios/replay.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "controller/attitude_controller.h"
#include "estimator/ekf.h"
#include "models/config.h"
#include "scenarios/estimator_files.h"
#include "scenarios/trajectory_metrics.h"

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
  // rig's): the standstill update holds it until it first moves.  Its
  // cameras' stamps are unsynchronised until shown otherwise: the time
  // offsets' prior σ is 30 ms, not the simulated rig's 10 ms (a camera
  // stamping 45 ms late is 4.5σ off under 10 ms, and the filter lost its
  // landmarks as the walk began: docs/hardware.md).
  if (settings_file.empty()) {
    p.estimator.ekf.zero_velocity.enabled = true;
    p.estimator.ekf.time_offset_sigma_s = 0.03;
  }
  ConfigReader::Read(doc, p);
  return p;
}

nlohmann::ordered_json RunReplay(drivers::SensorSource& dataset, const std::string& source,
                                 const ReplayParams& params, const std::string& out_dir) {
  StagedFolder folder(out_dir, "--out");
  const fs::path& partial = folder.dir();
  const auto& gt = dataset.ground_truth();
  const drivers::SensorCalibration& calib = dataset.calibration();

  // The world frame: the truth's, the filter starting at the truth's
  // position and yaw at the first replayed message (a simulated flight's
  // take-off pose), else the start's.  Data from before the truth begins
  // is not replayed (EuRoC's truth often starts a second after the IMU).
  std::optional<drivers::SensorMessage> first = dataset.Next();
  while (first && !gt.empty() && drivers::StampOf(*first) < gt.front().state.t_ns) first = dataset.Next();
  if (!first) throw ConfigError(source + ": no sensor data" + (gt.empty() ? "" : " within the ground truth's time span"));
  Eigen::Vector3d start_p = Eigen::Vector3d::Zero();
  double start_yaw = 0.0;
  if (const auto g0 = TruthAt(gt, drivers::StampOf(*first))) {
    start_p = g0->state.p_W_B;
    start_yaw = controller::YawOf(g0->state.q_W_B);
  }
  const estimator::EstimatorParams& e = params.estimator;
  estimator::Ekf ekf(e.ekf, calib.rig, calib.imu, e.entropy_mask, e.corners, start_p, start_yaw);

  nlohmann::ordered_json m;
  {
    {
      ReplayParams written = params;
      WriteText(partial / "config.yaml", YAML::Dump(ConfigWriter::Write(written)) + "\n");
    }
    File tum = OpenForWriting(partial / "estimate.tum"), csv = OpenForWriting(partial / "estimator.csv"),
         log = OpenForWriting(partial / "estimator.log");
    WriteTumHeader(tum.get());
    WriteEstimatorCsvHeader(csv.get());
    Trajectory estimate, truth;
    for (const auto& s : gt) truth.push_back({ToSeconds(s.state.t_ns), s.state.p_W_B, s.state.q_W_B});
    std::array<int, kCameraCount> frames{};
    std::vector<double> update_ms;
    double max_error = 0.0, gravity_error_deg = NAN, nees_sum = 0.0;
    int nees_count = 0;
    bool was_initialized = false;
    for (std::optional<drivers::SensorMessage> msg = std::move(first); msg; msg = dataset.Next()) {
      if (const ImuSample* s = std::get_if<ImuSample>(&*msg)) {
        ekf.AddImu(*s);
        if (ekf.initialized()) {
          const Odometry o = ekf.Estimate();
          WriteTumRow(tum.get(), o.t_ns, o.p_W_B, o.q_W_B);
          estimate.push_back({ToSeconds(o.t_ns), o.p_W_B, o.q_W_B});
          if (const auto g = TruthAt(gt, o.t_ns)) {
            max_error = std::max(max_error, (o.p_W_B - g->state.p_W_B).norm());
            if (!was_initialized) gravity_error_deg = TiltBetweenDeg(o.q_W_B, g->state.q_W_B);
          }
          was_initialized = true;
        }
      } else {
        const Image& im = std::get<Image>(*msg);
        ++frames[static_cast<std::size_t>(IndexOf(im.camera))];
        ekf.AddImage(im);
      }
      for (const auto& ev : ekf.TakeEvents()) std::fprintf(log.get(), "%.6f %s\n", ToSeconds(ev.t_ns), ev.text.c_str());
      for (const estimator::FrameReport& r : ekf.TakeReports()) {
        double err = NAN, nees = NAN;
        if (const auto g = TruthAt(gt, r.odometry.t_ns)) {
          err = (r.odometry.p_W_B - g->state.p_W_B).norm();
          nees = PositionNees(r.odometry.p_W_B, g->state.p_W_B, r.odometry.pose_covariance.topLeftCorner<3, 3>());
          if (std::isfinite(nees)) {
            nees_sum += nees;
            ++nees_count;
          }
        }
        update_ms.push_back(r.update_ms);
        WriteEstimatorCsvRow(csv.get(), r, err, nees);
      }
    }
    WriteTracksCsv(partial / "tracks.csv", ekf.TrackRecords());

    auto number = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(); };
    m["source"] = source;
    m["status"] = ekf.initialized() ? "ok" : "not_initialized";
    m["cameras"] = {{"visible", dataset.camera_origin(CameraId::kVisible)},
                    {"thermal", dataset.camera_origin(CameraId::kThermal)}};
    m["frames_visible"] = frames[0];
    m["frames_thermal"] = frames[1];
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
      ate = AbsoluteTrajectoryError(truth, estimate);
    }
    m["final_position_error_m"] = number(final_error);
    m["max_position_error_m"] = gt.empty() ? nlohmann::ordered_json() : number(max_error);
    m["ate_rmse_m"] = number(ate);
    m["distance_m"] = gt.empty() ? nlohmann::ordered_json() : number(distance);
    m["drift_percent"] = distance >= 1.0 ? number(100.0 * final_error / distance) : nlohmann::ordered_json();
    m["nees_position_mean"] = nees_count ? number(nees_sum / nees_count) : nlohmann::ordered_json();
    m["gravity_error_deg"] = number(gravity_error_deg);
    m["gyro_bias_error_rad_s"] = number(gyro_bias_error);
    double ms = 0.0;
    for (double v : update_ms) ms += v;
    m["estimator_ms_per_frame_mean"] = update_ms.empty() ? nlohmann::ordered_json() : number(ms / update_ms.size());
    m["estimator_ms_p99"] = update_ms.empty() ? nlohmann::ordered_json() : number(Quantile(update_ms, 0.99));
    m["time_offset_ms_visible"] = 1e3 * ekf.state().cameras[0].time_offset_s;
    m["time_offset_ms_thermal"] = 1e3 * ekf.state().cameras[1].time_offset_s;
    m["features_inserted"] = ekf.inserted_total(0) + ekf.inserted_total(1);
    m["diverged"] = ekf.diverged();
    m["resets"] = ekf.resets();
    WriteText(partial / "metrics.json", m.dump(2) + "\n");
  }
  folder.Commit();
  return m;
}

}  // namespace murk
