#include "apps/cli/calibrate_command.h"

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <optional>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/euroc_dataset.h"
#include "drivers/kalibr_yaml.h"
#include "models/geometry.h"
#include "models/output_folder.h"
#include "models/params.h"
#include "calibration/image_set.h"
#include "calibration/imu_calibration.h"
#include "calibration/opencv_calibration.h"
#include "calibration/rig_calibration.h"
#include "calibration/target.h"
#include "apps/cli/python_script.h"

namespace murk::calibration {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

// One camera's images and the target found in each (empty: not found).
struct CameraViews {
  std::string camera;
  std::string folder;
  int width{0}, height{0};
  std::vector<ImageFile> images;
  std::vector<Detection> detections;

  std::size_t seen() const {
    return static_cast<std::size_t>(
        std::count_if(detections.begin(), detections.end(), [](const Detection& d) { return d.size() > 0; }));
  }
};

// The images are read and searched on every core (each image by one
// thread, so the detections are the same for any number of threads); the
// first image that cannot be read, or whose size differs from the first
// image's, is the error.
CameraViews DetectAll(const std::string& dataset, const std::string& camera, const Target& target) {
  CameraViews v;
  v.camera = camera;
  v.folder = CameraFolder(dataset, camera);
  v.images = ListImages(dataset, camera);
  const std::size_t n = v.images.size();
  std::vector<cv::Size> sizes(n);
  v.detections.resize(n);
  std::atomic<std::size_t> next{0}, done{0};
  const bool tty = ::isatty(STDERR_FILENO);
  const auto work = [&](bool reports) {
    for (std::size_t i; (i = next++) < n;) {
      const cv::Mat grey = ReadGrey8(v.images[i].path);
      sizes[i] = grey.size();
      if (!grey.empty()) v.detections[i] = Detect(target, grey);
      ++done;
      if (tty && reports)
        std::fprintf(stderr, "\r%s: detecting the target, image %zu of %zu ", camera.c_str(), done.load(), n);
    }
  };
  std::vector<std::thread> helpers;
  for (unsigned t = 1; t < std::max(1u, std::thread::hardware_concurrency()); ++t) helpers.emplace_back(work, false);
  work(true);
  for (std::thread& h : helpers) h.join();
  if (tty) std::fputs("\r\033[K", stderr);
  for (std::size_t i = 0; i < n; ++i) {
    if (sizes[i].empty()) throw ConfigError(v.images[i].path + ": cannot read as an image");
    if (sizes[i] != sizes[0])
      throw ConfigError(v.images[i].path + ": " + std::to_string(sizes[i].width) + "x" +
                        std::to_string(sizes[i].height) + ", the camera's first image is " +
                        std::to_string(sizes[0].width) + "x" + std::to_string(sizes[0].height));
  }
  if (n > 0) {
    v.width = sizes[0].width;
    v.height = sizes[0].height;
  }
  return v;
}

// Fraction of a 12×8 grid of image cells holding at least one corner.
double Coverage(const CameraViews& v) {
  constexpr int kCols = 12, kRows = 8;
  std::vector<bool> cell(kCols * kRows, false);
  for (const Detection& d : v.detections)
    for (const Eigen::Vector2d& uv : d.uv) {
      const int c = std::clamp(static_cast<int>(uv.x() / v.width * kCols), 0, kCols - 1);
      const int r = std::clamp(static_cast<int>(uv.y() / v.height * kRows), 0, kRows - 1);
      cell[static_cast<std::size_t>(r * kCols + c)] = true;
    }
  return static_cast<double>(std::count(cell.begin(), cell.end(), true)) / cell.size();
}

// Refuses datasets that cannot determine a camera, before any solving.
void CheckViews(const CameraViews& v, const CalibrateOptions& o, const Target& target) {
  const std::size_t seen = v.seen();
  if (seen == 0)
    throw ConfigError(v.folder + ": the target of " + o.target_file + " (" + target.Describe() + ") found in none of the " +
                      std::to_string(v.images.size()) + " images");
  if (seen < static_cast<std::size_t>(o.min_views))
    throw ConfigError(v.folder + ": too few views: the target found in " + std::to_string(seen) + " of " +
                      std::to_string(v.images.size()) + " images, at least " + std::to_string(o.min_views) + " needed");
  const double coverage = Coverage(v);
  if (coverage < o.min_coverage) {
    char b[200];
    std::snprintf(b, sizeof b,
                  ": degenerate coverage: the target's corners reach %.0f %% of the image (12x8 cells), at least "
                  "%.0f %% needed: show the target in the corners and edges too",
                  100 * coverage, 100 * o.min_coverage);
    throw ConfigError(v.folder + b);
  }
}

// The detections of the views that see the target, and their image indices.
std::vector<Detection> SeenViews(const CameraViews& v, std::vector<std::size_t>* image_of_view) {
  std::vector<Detection> views;
  for (std::size_t i = 0; i < v.detections.size(); ++i)
    if (v.detections[i].size() > 0) {
      views.push_back(v.detections[i]);
      image_of_view->push_back(i);
    }
  return views;
}

// Views that all show the target at one orientation (one view repeated, a
// camera that did not move) leave the focal length to the distortion and the
// noise: at least `min_orientations` of OpenCV's views must differ from each
// other by more than 5°.
void CheckOrientations(const CameraViews& v, const OpenCvCalibration& ocv, const CalibrateOptions& o) {
  std::vector<Eigen::Matrix3d> distinct;
  for (const Eigen::Isometry3d& T : ocv.T_C_T) {
    const bool known = std::any_of(distinct.begin(), distinct.end(), [&](const Eigen::Matrix3d& R) {
      return Eigen::AngleAxisd(R.transpose() * T.linear()).angle() < Radians(5.0);
    });
    if (!known) distinct.push_back(T.linear());
  }
  if (distinct.size() < static_cast<std::size_t>(o.min_orientations))
    throw ConfigError(v.folder + ": degenerate views: the " + std::to_string(ocv.T_C_T.size()) +
                      " views show the target at " + std::to_string(distinct.size()) +
                      " orientation(s) more than 5 deg apart, at least " + std::to_string(o.min_orientations) +
                      " needed: tilt the target between the views");
}

// A solved camera's 1σ of fu must be small: otherwise the views (all alike,
// or all fronto-parallel) leave the focal length to the noise.
void CheckDetermined(const RigSolution& s, const std::vector<CameraViews>& cams, const CalibrateOptions& o) {
  for (std::size_t c = 0; c < cams.size(); ++c) {
    const double relative = s.sigma_camera[c][0] / s.cameras[c].k[0];
    if (!(relative <= o.max_relative_focal_sigma)) {
      char b[240];
      std::snprintf(b, sizeof b,
                    ": degenerate views: 1 sigma of fu is %.2g %% (at most %.2g %%): tilt the target and vary the "
                    "distance between the views",
                    100 * relative, 100 * o.max_relative_focal_sigma);
      throw ConfigError(cams[c].folder + b);
    }
  }
}

std::vector<double> Vec(const std::array<double, 4>& a) { return {a.begin(), a.end()}; }

// The observations of camera `camera` for the problem; frame_of_image maps an
// image index to its frame (−1: none).
void AddObservations(const CameraViews& v, int camera, const std::vector<int>& frame_of_image, RigProblem& p) {
  for (std::size_t i = 0; i < v.detections.size(); ++i) {
    if (frame_of_image[i] < 0) continue;
    for (std::size_t j = 0; j < v.detections[i].size(); ++j)
      p.observations.push_back({frame_of_image[i], camera, v.detections[i].ids[j], v.detections[i].uv[j]});
  }
}

// OpenCV's radtan calibration as the start of the chosen model: radtan as it
// is, equidistant with the same pinhole and no distortion (θ ≈ r·(1 − r²/3)
// is close to the barrel distortion of wide lenses).
CameraParams InitialCamera(const OpenCvCalibration& ocv, DistortionModel model) {
  CameraParams c = ocv.camera;
  c.model = model;
  if (model == DistortionModel::kEquidistant) c.d = {0.0, 0.0, 0.0, 0.0};
  return c;
}

// ---- output ---------------------------------------------------------------

struct ViewStats {
  std::size_t image{0};
  int corners{0};
  double rms_px{0.0};
  std::vector<int> outlier_ids;
};

// Per view of camera `camera`: its corners, RMS and outliers.
std::vector<ViewStats> StatsOfViews(const RigProblem& p, const RigSolution& s, int camera,
                                    const std::vector<std::size_t>& image_of_frame) {
  std::map<int, ViewStats> by_frame;
  std::map<int, double> sum;
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    const Observation& o = p.observations[i];
    if (o.camera != camera) continue;
    ViewStats& v = by_frame[o.frame];
    v.image = image_of_frame[static_cast<std::size_t>(o.frame)];
    if (!s.inlier[i]) {
      v.outlier_ids.push_back(o.corner_id);
      continue;
    }
    ++v.corners;
    sum[o.frame] += s.residual_px[i].squaredNorm();
  }
  std::vector<ViewStats> out;
  for (auto& [frame, v] : by_frame) {
    v.rms_px = v.corners > 0 ? std::sqrt(sum[frame] / v.corners) : 0.0;
    out.push_back(v);
  }
  return out;
}

// The image of a view with its corners (green) and their errors ×20 (red).
void DrawView(const CameraViews& v, const ViewStats& stats, const RigProblem& p, const RigSolution& s, int camera,
              int frame, const fs::path& file) {
  cv::Mat grey = ReadGrey8(v.images[stats.image].path), image;
  cv::cvtColor(grey, image, cv::COLOR_GRAY2BGR);
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    const Observation& o = p.observations[i];
    if (o.camera != camera || o.frame != frame) continue;
    const cv::Point2d z(o.uv.x(), o.uv.y());
    const cv::Point2d e = z + 20.0 * cv::Point2d(s.residual_px[i].x(), s.residual_px[i].y());
    const cv::Scalar colour = s.inlier[i] ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 0, 255);
    cv::line(image, z, e, colour, 1, cv::LINE_AA);
    cv::circle(image, z, 2, s.inlier[i] ? cv::Scalar(0, 200, 0) : cv::Scalar(255, 0, 255), 1, cv::LINE_AA);
  }
  char label[160];
  std::snprintf(label, sizeof label, "%s %s: RMS %.3f px, %d corners, %zu outliers (errors x20)", v.camera.c_str(),
                v.images[stats.image].key.c_str(), stats.rms_px, stats.corners, stats.outlier_ids.size());
  cv::putText(image, label, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(image, label, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  if (!cv::imwrite(file.string(), image)) throw std::runtime_error(file.string() + ": cannot write");
}

// One camera's part of calibration.json, views.csv and residuals.csv, and
// its worst views drawn.
ordered_json WriteCamera(const fs::path& dir, const CameraViews& v, const RigProblem& p, const RigSolution& s,
                         int camera, const std::vector<std::size_t>& image_of_frame, const OpenCvCalibration& ocv,
                         std::string& views_csv, std::string& residuals_csv) {
  const auto c = static_cast<std::size_t>(camera);
  const CameraParams& cam = s.cameras[c];
  const std::vector<ViewStats> stats = StatsOfViews(p, s, camera, image_of_frame);
  std::map<std::size_t, int> frame_of_image;
  for (std::size_t f = 0; f < image_of_frame.size(); ++f) frame_of_image[image_of_frame[f]] = static_cast<int>(f);

  ordered_json outliers = ordered_json::array();
  int corners = 0, outlier_count = 0;
  double sum = 0.0;
  for (const ViewStats& st : stats) {
    corners += st.corners;
    outlier_count += static_cast<int>(st.outlier_ids.size());
    sum += st.rms_px * st.rms_px * st.corners;
    char line[400];
    std::snprintf(line, sizeof line, "%s,%s,%s,%d,%.6f,%zu\n", v.camera.c_str(), v.images[st.image].key.c_str(),
                  v.images[st.image].path.c_str(), st.corners, st.rms_px, st.outlier_ids.size());
    views_csv += line;
    if (!st.outlier_ids.empty()) outliers.push_back({{"view", v.images[st.image].key}, {"corner_ids", st.outlier_ids}});
  }
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    const Observation& o = p.observations[i];
    if (o.camera != camera) continue;
    char line[200];
    std::snprintf(line, sizeof line, "%s,%s,%d,%.4f,%.4f,%.5f,%.5f,%d\n", v.camera.c_str(),
                  v.images[image_of_frame[static_cast<std::size_t>(o.frame)]].key.c_str(), o.corner_id, o.uv.x(),
                  o.uv.y(), s.residual_px[i].x(), s.residual_px[i].y(), s.inlier[i] ? 1 : 0);
    residuals_csv += line;
  }

  // The three worst views by RMS.
  std::vector<ViewStats> worst = stats;
  std::sort(worst.begin(), worst.end(), [](const ViewStats& a, const ViewStats& b) { return a.rms_px > b.rms_px; });
  for (std::size_t i = 0; i < std::min<std::size_t>(3, worst.size()); ++i)
    DrawView(v, worst[i], p, s, camera, frame_of_image[worst[i].image],
             dir / ("worst_view_" + v.camera + "_" + std::to_string(i + 1) + ".png"));

  const std::array<double, 8>& sig = s.sigma_camera[c];
  return {{"camera", v.camera},
          {"model", NameOfValue(cam.model)},
          {"resolution", {cam.width, cam.height}},
          {"intrinsics", Vec(cam.k)},
          {"distortion", Vec(cam.d)},
          {"sigma", {{"intrinsics", {sig[0], sig[1], sig[2], sig[3]}}, {"distortion", {sig[4], sig[5], sig[6], sig[7]}}}},
          {"rms_px", corners > 0 ? std::sqrt(sum / corners) : 0.0},
          {"views_used", stats.size()},
          {"images", v.images.size()},
          {"corners_used", corners},
          {"outliers_removed", outlier_count},
          {"outliers", outliers},
          {"opencv", {{"intrinsics", Vec(ocv.camera.k)}, {"distortion", Vec(ocv.camera.d)}, {"rms_px", ocv.rms_px}}}};
}

drivers::SensorYamlCamera SensorYaml(const CameraParams& c, const Eigen::Isometry3d& T_BS, double rate_hz) {
  return {T_BS, rate_hz, c.width, c.height, c.k, drivers::SensorYamlDistortionName(c.model), Vec(c.d)};
}

// The dataset's own sensor.yaml rate, or 20 Hz.
double RateOf(const CameraViews& v) {
  const fs::path yaml = fs::path(v.folder) / "sensor.yaml";
  if (!fs::exists(yaml)) return 20.0;
  try {
    return drivers::ReadCameraSensorYaml(yaml.string()).rate_hz;
  } catch (const ConfigError&) {
    return 20.0;
  }
}

void WriteReport(const fs::path& dir) {
  if (!cli::RunPythonScript("calibration_report.py", {dir.string()}))
    std::fprintf(stderr, "murk: warning: no report (tools/calibration_report.py failed)\n");
}

// ---- printing ---------------------------------------------------------------

void PrintRow(const char* label, const std::array<double, 4>& k, const std::array<double, 4>& d,
              std::optional<double> rms) {
  std::printf("  %-14s %9.3f %9.3f %9.3f %9.3f  %10.6f %10.6f %10.6f %10.6f", label, k[0], k[1], k[2], k[3], d[0], d[1],
              d[2], d[3]);
  if (rms) std::printf("  %7.4f", *rms);
  std::printf("\n");
}

void PrintDifference(const char* label, const std::array<double, 4>& k, const CameraIntrinsics& ref) {
  std::printf("  %-22s fu %+.3f %%  fv %+.3f %%  cu %+.2f px  cv %+.2f px\n", label, 100 * (k[0] / ref.fx - 1),
              100 * (k[1] / ref.fy - 1), k[2] - ref.cx, k[3] - ref.cy);
}

// The table of one camera: murk, its 1σ, OpenCV, and the reference.
void PrintCamera(const CameraViews& v, const CameraParams& cam, const std::array<double, 8>& sigma, double rms,
                 const OpenCvCalibration& ocv, const std::optional<CameraCalibration>& ref) {
  std::printf("%s (%s)          fu        fv        cu        cv  %10s %10s %10s %10s   RMS px\n", v.camera.c_str(),
              NameOfValue(cam.model), "k1", "k2", cam.model == DistortionModel::kRadTan ? "p1" : "k3",
              cam.model == DistortionModel::kRadTan ? "p2" : "k4");
  PrintRow("murk (Ceres)", cam.k, cam.d, rms);
  PrintRow("  1 sigma", {sigma[0], sigma[1], sigma[2], sigma[3]}, {sigma[4], sigma[5], sigma[6], sigma[7]}, {});
  PrintRow("OpenCV radtan", ocv.camera.k, ocv.camera.d, ocv.rms_px);
  if (!ref) return;
  const CameraIntrinsics& r = ref->intrinsics;
  PrintRow("reference", {r.fx, r.fy, r.cx, r.cy}, r.Coefficients(), {});
  PrintDifference("murk - reference", cam.k, r);
  PrintDifference("OpenCV - reference", ocv.camera.k, r);
}

std::optional<CameraCalibration> Reference(const CalibrateOptions& o, std::size_t camera) {
  if (o.references.size() <= camera) return std::nullopt;
  return drivers::ReadCameraSensorYaml(o.references[camera]);
}

ordered_json ReferenceJson(const CameraCalibration& r) {
  const CameraIntrinsics& k = r.intrinsics;
  const std::array<double, 4> d = k.Coefficients();
  return {{"intrinsics", {k.fx, k.fy, k.cx, k.cy}}, {"model", NameOfValue(k.distortion)}, {"distortion", d}};
}

// Everything both commands do before solving: the target, the detections
// (checked), OpenCV's calibration of each camera.
struct Prepared {
  Target target;
  std::vector<CameraViews> cams;
  std::vector<OpenCvCalibration> ocv;
  std::vector<std::vector<std::size_t>> image_of_view;  // per camera: OpenCV view → image
  std::string out_dir;
};

Prepared Prepare(const CalibrateOptions& o) {
  if (o.out_dir.empty()) throw std::logic_error("calibrate: no output folder");
  Prepared p{ReadTarget(o.target_file), {}, {}, {}, o.out_dir};
  StagedFolder::RefuseExisting(p.out_dir, "--out");
  for (std::size_t c = 0; c < o.references.size(); ++c) drivers::ReadCameraSensorYaml(o.references[c]);
  for (const std::string& camera : o.cameras) {
    p.cams.push_back(DetectAll(o.dataset, camera, p.target));
    const CameraViews& v = p.cams.back();
    CheckViews(v, o, p.target);
    std::size_t corners = 0;
    for (const Detection& d : v.detections) corners += d.size();
    std::printf("%s: %zu images %dx%d, the target in %zu (%zu corners); %s\n", v.folder.c_str(), v.images.size(),
                v.width, v.height, v.seen(), corners, p.target.Describe().c_str());
    p.image_of_view.emplace_back();
    const std::vector<Detection> views = SeenViews(v, &p.image_of_view.back());
    p.ocv.push_back(CalibrateWithOpenCv(p.target, views, v.width, v.height));
    CheckOrientations(v, p.ocv.back(), o);
  }
  return p;
}

// The keys that pair the two cameras' images: the images' own keys (file
// names, or stamps taken together), except in an EuRoC dataset whose
// cameras stamp with different delays (timeshift_cam_imu in their
// sensor.yaml, murk's time_offset_s): there a camera-1 image takes the key of
// the camera-0 image exposed within `tolerance_ns` of it, exposure =
// stamp − time offset.
std::array<std::vector<std::string>, 2> PairKeys(const std::vector<CameraViews>& cams, std::int64_t tolerance_ns) {
  std::array<std::vector<std::string>, 2> keys;
  std::array<std::vector<std::int64_t>, 2> exposure;
  bool stamped = true;
  for (std::size_t c = 0; c < 2; ++c) {
    const fs::path yaml = fs::path(cams[c].folder) / "sensor.yaml";
    const double offset_s = fs::exists(yaml) ? drivers::ReadCameraSensorYaml(yaml.string()).mount.time_offset_s : 0.0;
    for (const ImageFile& f : cams[c].images) {
      keys[c].push_back(f.key);
      stamped = stamped && f.stamp_ns.has_value();
      exposure[c].push_back(f.stamp_ns.value_or(0) - static_cast<std::int64_t>(std::llround(offset_s * 1e9)));
    }
  }
  if (!stamped) return keys;
  for (std::size_t i = 0; i < keys[1].size(); ++i) {
    const auto it = std::lower_bound(exposure[0].begin(), exposure[0].end(), exposure[1][i] - tolerance_ns);
    if (it != exposure[0].end() && std::llabs(*it - exposure[1][i]) <= tolerance_ns)
      keys[1][i] = keys[0][static_cast<std::size_t>(it - exposure[0].begin())];
    else
      keys[1][i] = "unpaired " + keys[1][i];
  }
  return keys;
}

std::string ViewsCsvHeader() { return "camera,view,image,corners,rms_px,outliers\n"; }
std::string ResidualsCsvHeader() { return "camera,view,corner_id,u_px,v_px,du_px,dv_px,inlier\n"; }

}  // namespace

int CalibrateIntrinsics(const CalibrateOptions& o) {
  Prepared prep = Prepare(o);
  const CameraViews& v = prep.cams[0];
  const OpenCvCalibration& ocv = prep.ocv[0];

  // One camera; a frame per view that sees the target, starting from OpenCV.
  RigProblem p;
  p.cameras = {InitialCamera(ocv, o.model)};
  p.T_C0_C = {Eigen::Isometry3d::Identity()};
  p.T_C0_T = ocv.T_C_T;
  std::vector<int> frame_of_image(v.images.size(), -1);
  for (std::size_t f = 0; f < prep.image_of_view[0].size(); ++f) frame_of_image[prep.image_of_view[0][f]] = static_cast<int>(f);
  AddObservations(v, 0, frame_of_image, p);
  const RigSolution s = SolveRig(prep.target, p, {});
  CheckDetermined(s, prep.cams, o);

  StagedFolder out(prep.out_dir, "--out");
  std::string views_csv = ViewsCsvHeader(), residuals_csv = ResidualsCsvHeader();
  ordered_json j = WriteCamera(out.dir(), v, p, s, 0, prep.image_of_view[0], ocv, views_csv, residuals_csv);
  j["target"] = prep.target.Describe();
  j["converged"] = s.converged;
  const std::optional<CameraCalibration> ref = Reference(o, 0);
  if (ref) j["reference"] = ReferenceJson(*ref);
  drivers::WriteCameraSensorYaml((out.dir() / "sensor.yaml").string(),
                                 SensorYaml(s.cameras[0], Eigen::Isometry3d::Identity(), RateOf(v)),
                                 v.camera + ", murk calibrate intrinsics (" + NameOfValue(o.model) +
                                     "); T_BS not calibrated (the identity)");
  WriteText(out.dir() / "calibration.json", j.dump(2) + "\n");
  WriteText(out.dir() / "views.csv", views_csv);
  WriteText(out.dir() / "residuals.csv", residuals_csv);
  WriteReport(out.dir());
  out.Commit();

  PrintCamera(v, s.cameras[0], s.sigma_camera[0], j["rms_px"].get<double>(), ocv, ref);
  std::printf("  %d views, %d corners, %d outliers removed (> %.1f x RMS), %d iterations%s\n",
              j["views_used"].get<int>(), j["corners_used"].get<int>(), j["outliers_removed"].get<int>(), 3.0,
              s.iterations, s.converged ? "" : " (not converged)");
  std::printf("%s/report.html\n", prep.out_dir.c_str());
  return 0;
}

namespace {

// The frames of a stereo calibration: every image key in which either
// camera sees the target, with each camera's OpenCV view (−1: none); the
// synchronised ones (both) give the first guess of T_C0_C1, the chordal
// mean of T_C0_T·T_C1_T⁻¹ over them.
struct StereoFrames {
  std::map<std::string, std::array<int, 2>> view_of_key;
  int pairs{0};
  Eigen::Isometry3d T_C0_C1{Eigen::Isometry3d::Identity()};
};

StereoFrames PairStereoViews(const Prepared& prep, const CalibrateOptions& o) {
  StereoFrames f;
  const std::array<std::vector<std::string>, 2> pair_keys = PairKeys(prep.cams, 1'000'000);
  for (int c = 0; c < 2; ++c)
    for (std::size_t i = 0; i < prep.image_of_view[static_cast<std::size_t>(c)].size(); ++i) {
      const std::size_t image = prep.image_of_view[static_cast<std::size_t>(c)][i];
      auto it = f.view_of_key.emplace(pair_keys[static_cast<std::size_t>(c)][image], std::array<int, 2>{-1, -1}).first;
      it->second[static_cast<std::size_t>(c)] = static_cast<int>(i);
    }
  Eigen::Matrix3d R_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d p_sum = Eigen::Vector3d::Zero();
  for (const auto& [key, views] : f.view_of_key) {
    if (views[0] < 0 || views[1] < 0) continue;
    const Eigen::Isometry3d T_C0_C1 = prep.ocv[0].T_C_T[static_cast<std::size_t>(views[0])] *
                                      prep.ocv[1].T_C_T[static_cast<std::size_t>(views[1])].inverse();
    R_sum += T_C0_C1.linear();
    p_sum += T_C0_C1.translation();
    ++f.pairs;
  }
  if (f.pairs < 3)
    throw ConfigError(o.dataset + ": " + prep.cams[0].camera + " and " + prep.cams[1].camera +
                      " see the target together in " + std::to_string(f.pairs) +
                      " frames (same file name, or exposures within 1 ms), at least 3 needed");
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R_sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  f.T_C0_C1.linear() = svd.matrixU() * svd.matrixV().transpose();
  if (f.T_C0_C1.linear().determinant() < 0) throw ConfigError(o.dataset + ": the stereo views disagree on the rotation");
  f.T_C0_C1.translation() = p_sum / f.pairs;
  return f;
}

// The rig problem of the two cameras over those frames; image_of_frame
// gets each camera's image per frame.
RigProblem StereoProblem(const Prepared& prep, const StereoFrames& f, DistortionModel model,
                         std::vector<std::vector<std::size_t>>& image_of_frame) {
  RigProblem p;
  p.cameras = {InitialCamera(prep.ocv[0], model), InitialCamera(prep.ocv[1], model)};
  p.T_C0_C = {Eigen::Isometry3d::Identity(), f.T_C0_C1};
  std::vector<std::vector<int>> frame_of_image = {std::vector<int>(prep.cams[0].images.size(), -1),
                                                  std::vector<int>(prep.cams[1].images.size(), -1)};
  image_of_frame.assign(2, {});
  for (const auto& [key, views] : f.view_of_key) {
    const int frame = static_cast<int>(p.T_C0_T.size());
    p.T_C0_T.push_back(views[0] >= 0 ? prep.ocv[0].T_C_T[static_cast<std::size_t>(views[0])]
                                     : f.T_C0_C1 * prep.ocv[1].T_C_T[static_cast<std::size_t>(views[1])]);
    for (std::size_t c = 0; c < 2; ++c) {
      const std::size_t image = views[c] >= 0 ? prep.image_of_view[c][static_cast<std::size_t>(views[c])] : 0;
      if (views[c] >= 0) frame_of_image[c][image] = frame;
      image_of_frame[c].push_back(image);  // (unused where the camera does not see the target)
    }
  }
  AddObservations(prep.cams[0], 0, frame_of_image[0], p);
  AddObservations(prep.cams[1], 1, frame_of_image[1], p);
  return p;
}

// T_C0_C1 of a solution and its 1σ: angle-axis [deg], translation and
// baseline [m] (σ of |t| along t).
struct StereoExtrinsics {
  Eigen::Isometry3d T;
  Eigen::Vector3d rotation_deg, rotation_sigma_deg, t, t_sigma;
  double angle_deg, baseline, baseline_sigma;
};

StereoExtrinsics ExtrinsicsOf(const RigSolution& s) {
  StereoExtrinsics x;
  x.T = s.T_C0_C[1];
  const Eigen::AngleAxisd aa(x.T.linear());
  x.angle_deg = Degrees(aa.angle());
  x.rotation_deg = Degrees(aa.angle()) * aa.axis();
  const Eigen::Matrix<double, 6, 6>& E = s.covariance_T_C0_C[1];
  x.rotation_sigma_deg = E.topLeftCorner<3, 3>().diagonal().cwiseSqrt() * Degrees(1.0);
  x.t = x.T.translation();
  x.t_sigma = E.bottomRightCorner<3, 3>().diagonal().cwiseSqrt();
  x.baseline = x.t.norm();
  x.baseline_sigma = std::sqrt((x.t / x.baseline).dot(E.bottomRightCorner<3, 3>() * (x.t / x.baseline)));
  return x;
}

// calibration.json's stereo keys, and the reference's where both cameras
// have one (T_ref gets the reference T_C0_C1).
ordered_json StereoJson(const StereoExtrinsics& x, const CalibrateOptions& o, std::optional<Eigen::Isometry3d>* T_ref) {
  ordered_json j;
  ordered_json M = ordered_json::array();
  for (int r = 0; r < 4; ++r) M.push_back({x.T.matrix()(r, 0), x.T.matrix()(r, 1), x.T.matrix()(r, 2), x.T.matrix()(r, 3)});
  j["T_cam0_cam1"] = M;
  j["rotation_deg"] = {x.rotation_deg.x(), x.rotation_deg.y(), x.rotation_deg.z()};
  j["rotation_sigma_deg"] = {x.rotation_sigma_deg.x(), x.rotation_sigma_deg.y(), x.rotation_sigma_deg.z()};
  j["rotation_angle_deg"] = x.angle_deg;
  j["translation_m"] = {x.t.x(), x.t.y(), x.t.z()};
  j["translation_sigma_m"] = {x.t_sigma.x(), x.t_sigma.y(), x.t_sigma.z()};
  j["baseline_m"] = x.baseline;
  j["baseline_sigma_m"] = x.baseline_sigma;
  const std::optional<CameraCalibration> r0 = Reference(o, 0), r1 = Reference(o, 1);
  if (r0 && r1) {
    *T_ref = r0->mount.T_B_C().inverse() * r1->mount.T_B_C();
    const Eigen::Isometry3d& R = **T_ref;
    j["reference_baseline_m"] = R.translation().norm();
    j["reference_translation_m"] = {R.translation().x(), R.translation().y(), R.translation().z()};
    j["reference_rotation_error_deg"] = Degrees(Eigen::AngleAxisd(R.linear().transpose() * x.T.linear()).angle());
  }
  return j;
}

void PrintStereo(const Prepared& prep, const StereoExtrinsics& x, const std::optional<Eigen::Isometry3d>& T_ref,
                 const RigProblem& p, const RigSolution& s, int pairs) {
  std::printf("T_%s_%s: rotation [%.4f %.4f %.4f] deg (1 sigma %.4f %.4f %.4f), angle %.4f deg\n",
              prep.cams[0].camera.c_str(), prep.cams[1].camera.c_str(), x.rotation_deg.x(), x.rotation_deg.y(),
              x.rotation_deg.z(), x.rotation_sigma_deg.x(), x.rotation_sigma_deg.y(), x.rotation_sigma_deg.z(),
              x.angle_deg);
  std::printf("  translation [%.5f %.5f %.5f] m (1 sigma %.5f %.5f %.5f)\n", x.t.x(), x.t.y(), x.t.z(), x.t_sigma.x(),
              x.t_sigma.y(), x.t_sigma.z());
  std::printf("  baseline %.5f m +- %.5f", x.baseline, x.baseline_sigma);
  if (T_ref) {
    const Eigen::AngleAxisd d(T_ref->linear().transpose() * x.T.linear());
    std::printf("   reference %.5f m (difference %+.2f mm, rotation %.3f deg)", T_ref->translation().norm(),
                1000 * (x.baseline - T_ref->translation().norm()), Degrees(d.angle()));
  }
  std::printf("\n  %zu frames (%d synchronised), RMS %.4f px, %d iterations%s\n", p.T_C0_T.size(), pairs, s.rms_px,
              s.iterations, s.converged ? "" : " (not converged)");
  std::printf("%s/report.html\n", prep.out_dir.c_str());
}

}  // namespace

int CalibrateStereo(const CalibrateOptions& o) {
  Prepared prep = Prepare(o);
  const StereoFrames frames = PairStereoViews(prep, o);
  std::vector<std::vector<std::size_t>> image_of_frame;
  const RigProblem p = StereoProblem(prep, frames, o.model, image_of_frame);
  const RigSolution s = SolveRig(prep.target, p, {});
  CheckDetermined(s, prep.cams, o);
  const StereoExtrinsics x = ExtrinsicsOf(s);

  StagedFolder out(prep.out_dir, "--out");
  std::string views_csv = ViewsCsvHeader(), residuals_csv = ResidualsCsvHeader();
  ordered_json cams = ordered_json::array();
  for (std::size_t c = 0; c < 2; ++c) {
    const CameraViews& v = prep.cams[c];
    cams.push_back(WriteCamera(out.dir(), v, p, s, static_cast<int>(c), image_of_frame[c], prep.ocv[c], views_csv,
                               residuals_csv));
    const std::optional<CameraCalibration> ref = Reference(o, c);
    if (ref) cams.back()["reference"] = ReferenceJson(*ref);
    fs::create_directories(out.dir() / v.camera);
    drivers::WriteCameraSensorYaml((out.dir() / v.camera / "sensor.yaml").string(),
                                   SensorYaml(s.cameras[c], s.T_C0_C[c], RateOf(v)),
                                   v.camera + ", murk calibrate stereo (" + NameOfValue(o.model) + "); body frame = " +
                                       prep.cams[0].camera + "'s");
  }
  ordered_json j = {{"cameras", cams},
                    {"target", prep.target.Describe()},
                    {"frames", p.T_C0_T.size()},
                    {"synchronised_frames", frames.pairs},
                    {"rms_px", s.rms_px},
                    {"converged", s.converged}};
  std::optional<Eigen::Isometry3d> T_ref;
  j.update(StereoJson(x, o, &T_ref));
  WriteText(out.dir() / "calibration.json", j.dump(2) + "\n");
  WriteText(out.dir() / "views.csv", views_csv);
  WriteText(out.dir() / "residuals.csv", residuals_csv);
  WriteReport(out.dir());
  out.Commit();

  for (std::size_t c = 0; c < 2; ++c)
    PrintCamera(prep.cams[c], s.cameras[c], s.sigma_camera[c], cams[c]["rms_px"].get<double>(), prep.ocv[c],
                Reference(o, c));
  PrintStereo(prep, x, T_ref, p, s, frames.pairs);
  return 0;
}

namespace {

// The camera a calibrate imu assumes: a calibration.json of calibrate
// intrinsics or a sensor.yaml (either model).
CameraParams KnownCamera(const std::string& file) {
  CameraParams c;
  if (fs::path(file).extension() == ".json") {
    std::ifstream in(file);
    if (!in) throw ConfigError(file + ": cannot read");
    ordered_json j;
    try {
      j = ordered_json::parse(in);
      if (j.contains("cameras")) throw ConfigError(file + ": a stereo calibration: give one camera's sensor.yaml");
      const std::string name = j.at("model").get<std::string>();
      const std::optional<DistortionModel> model = ValueOfName<DistortionModel>(name);
      if (!model) throw ConfigError(file + ": model: expected radtan or equidistant, got " + name);
      c.model = *model;
      c.width = j.at("resolution").at(0).get<int>();
      c.height = j.at("resolution").at(1).get<int>();
      for (std::size_t i = 0; i < 4; ++i) {
        c.k[i] = j.at("intrinsics").at(i).get<double>();
        c.d[i] = j.at("distortion").at(i).get<double>();
      }
    } catch (const ordered_json::exception& e) {
      throw ConfigError(file + ": not a calibration.json of murk calibrate intrinsics (" + e.what() + ")");
    }
    return c;
  }
  return FromIntrinsics(drivers::ReadCameraSensorYaml(file).intrinsics);
}

// The angle between the calibrated R_B_C and the reference's [deg].
double RotationErrorDeg(const ImuCalibration& c, const CameraCalibration& ref) {
  return Degrees(Eigen::AngleAxisd(ref.mount.T_B_C().linear().transpose() * c.R_B_C).angle());
}

}  // namespace

namespace {

// calibrate imu takes a view's target pose when at least this many corners
// are seen, and uses it when they fit it within this RMS.
constexpr std::size_t kMinPoseCorners = 12;
constexpr double kMaxPoseRmsPx = 2.0;

// What calibrate imu reads before detecting: the target, the gyro, the
// camera's known intrinsics and the translation (the dataset's sensor.yaml).
struct ImuInputs {
  Target target;
  std::string camera, folder, dataset_yaml, intrinsics_file;
  std::vector<ImuSample> imu;
  CameraParams known;
  std::optional<CameraCalibration> ref;
  Eigen::Vector3d p_B_C{Eigen::Vector3d::Zero()};
};

ImuInputs ReadImuInputs(const CalibrateOptions& o) {
  if (o.out_dir.empty()) throw std::logic_error("calibrate: no output folder");
  ImuInputs in;
  in.target = ReadTarget(o.target_file);
  StagedFolder::RefuseExisting(o.out_dir, "--out");
  in.camera = o.cameras.at(0);
  in.folder = CameraFolder(o.dataset, in.camera);
  in.imu = drivers::ReadEurocImu(o.dataset);
  in.dataset_yaml = (fs::path(in.folder) / "sensor.yaml").string();
  if (o.intrinsics_file.empty() && !fs::exists(in.dataset_yaml))
    throw ConfigError(in.folder + ": no sensor.yaml: give the camera's intrinsics with --intrinsics FILE");
  in.intrinsics_file = o.intrinsics_file.empty() ? in.dataset_yaml : o.intrinsics_file;
  in.known = KnownCamera(in.intrinsics_file);
  in.ref = Reference(o, 0);
  if (fs::exists(in.dataset_yaml)) in.p_B_C = drivers::ReadCameraSensorYaml(in.dataset_yaml).mount.position_m;
  return in;
}

// R_T_C of every stamped view with enough corners whose pose fits within
// kMaxPoseRmsPx (the others counted in `poor`), and views.csv's rows.
std::vector<CameraOrientation> TargetOrientations(const CameraViews& v, const ImuInputs& in, std::string& views_csv,
                                                  int& poor) {
  std::vector<CameraOrientation> orientations;
  views_csv = "camera,view,image,corners,outliers,pose_rms_px,used\n";
  for (std::size_t i = 0; i < v.images.size(); ++i) {
    if (v.detections[i].size() < kMinPoseCorners) continue;
    if (!v.images[i].stamp_ns)
      throw ConfigError(in.folder + ": calibrate imu needs an EuRoC ASL dataset (time stamps in data.csv), image " +
                        v.images[i].path + " has none");
    double rms = 0.0;
    int outliers = 0;
    const Eigen::Isometry3d T_C_T = SolveTargetPose(in.target, in.known, v.detections[i], &rms, &outliers);
    char line[400];
    std::snprintf(line, sizeof line, "%s,%s,%s,%zu,%d,%.4f,%d\n", in.camera.c_str(), v.images[i].key.c_str(),
                  v.images[i].path.c_str(), v.detections[i].size(), outliers, rms, rms <= kMaxPoseRmsPx ? 1 : 0);
    views_csv += line;
    if (rms > kMaxPoseRmsPx) {  // a wrong detection: its pose is not to be trusted
      ++poor;
      continue;
    }
    orientations.push_back({*v.images[i].stamp_ns, Eigen::Quaterniond(T_C_T.linear().transpose())});
  }
  return orientations;
}

ordered_json ImuJson(const ImuCalibration& c, const ImuInputs& in, const CameraMount& mount, const CameraViews& v,
                     std::size_t frames_used, int poor, const CalibrateOptions& o) {
  const Eigen::Vector3d sigma_deg = c.rotation_sigma_rad * Degrees(1.0);
  ordered_json R = ordered_json::array();
  for (int r = 0; r < 3; ++r) R.push_back({c.R_B_C(r, 0), c.R_B_C(r, 1), c.R_B_C(r, 2)});
  ordered_json j = {{"camera", in.camera},
                    {"target", in.target.Describe()},
                    {"intrinsics_from", in.intrinsics_file},
                    {"translation_from", fs::exists(in.dataset_yaml) ? in.dataset_yaml : "none (zero)"},
                    {"R_B_C", R},
                    {"rotation_rpy_rad", {mount.rotation_rpy_rad.x(), mount.rotation_rpy_rad.y(), mount.rotation_rpy_rad.z()}},
                    {"rotation_sigma_deg", {sigma_deg.x(), sigma_deg.y(), sigma_deg.z()}},
                    {"time_offset_s", c.time_offset_s},
                    {"time_offset_sigma_s", c.time_offset_sigma_s},
                    {"timeshift_cam_imu_s", -c.time_offset_s},
                    {"gyro_bias_rad_s", {c.gyro_bias.x(), c.gyro_bias.y(), c.gyro_bias.z()}},
                    {"gyro_bias_sigma_rad_s", {c.gyro_bias_sigma.x(), c.gyro_bias_sigma.y(), c.gyro_bias_sigma.z()}},
                    {"correlation_offset_s", c.correlation_offset_s},
                    {"correlation", c.correlation},
                    {"rms_rad", c.rms_rad},
                    {"frames_used", frames_used},
                    {"frames_poor", poor},
                    {"images", v.images.size()},
                    {"imu_samples", in.imu.size()},
                    {"pairs_used", c.pairs_used},
                    {"pairs_dropped", c.pairs_dropped},
                    {"converged", c.converged}};
  if (in.ref)
    j["reference"] = {{"file", o.references[0]},
                      {"rotation_rpy_rad", {in.ref->mount.rotation_rpy_rad.x(), in.ref->mount.rotation_rpy_rad.y(),
                                            in.ref->mount.rotation_rpy_rad.z()}},
                      {"time_offset_s", in.ref->mount.time_offset_s},
                      {"rotation_error_deg", RotationErrorDeg(c, *in.ref)},
                      {"time_offset_error_s", c.time_offset_s - in.ref->mount.time_offset_s}};
  return j;
}

std::string RatesCsv(const ImuCalibration& c) {
  std::string rates = "stamp_ns,camera_x,camera_y,camera_z,gyro_x,gyro_y,gyro_z\n";
  for (const ImuCalibration::Rate& r : c.rates) {
    char line[240];
    std::snprintf(line, sizeof line, "%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", static_cast<long long>(r.s_ns),
                  r.camera_B.x(), r.camera_B.y(), r.camera_B.z(), r.gyro_B.x(), r.gyro_B.y(), r.gyro_B.z());
    rates += line;
  }
  return rates;
}

void PrintImu(const ImuCalibration& c, const ImuInputs& in, const CameraMount& mount, const CameraViews& v,
              std::size_t frames_used, int poor, const std::string& out_dir) {
  const Eigen::Vector3d rpy_deg = mount.rotation_rpy_rad * Degrees(1.0);
  const Eigen::Vector3d sigma_deg = c.rotation_sigma_rad * Degrees(1.0);
  const std::vector<ImuSample>& imu = in.imu;
  std::printf("%s: %zu images, the target's pose in %zu (%d poor views dropped); intrinsics from %s\n",
              in.folder.c_str(), v.images.size(), frames_used, poor, in.intrinsics_file.c_str());
  std::printf("  IMU: %zu samples over %.1f s\n", imu.size(), 1e-9 * static_cast<double>(imu.back().t_ns - imu.front().t_ns));
  std::printf("  correlation       time offset %+8.3f ms (rho %.4f)\n", 1e3 * c.correlation_offset_s, c.correlation);
  std::printf("  murk (Ceres)      time offset %+8.3f ms +- %.3f   rotation rpy [%.4f %.4f %.4f] deg +- [%.4f %.4f %.4f]\n",
              1e3 * c.time_offset_s, 1e3 * c.time_offset_sigma_s, rpy_deg.x(), rpy_deg.y(), rpy_deg.z(), sigma_deg.x(),
              sigma_deg.y(), sigma_deg.z());
  std::printf("                    gyro bias [%.5f %.5f %.5f] rad/s\n", c.gyro_bias.x(), c.gyro_bias.y(), c.gyro_bias.z());
  if (in.ref) {
    const Eigen::Vector3d r = in.ref->mount.rotation_rpy_rad * Degrees(1.0);
    std::printf("  reference         time offset %+8.3f ms            rotation rpy [%.4f %.4f %.4f] deg\n",
                1e3 * in.ref->mount.time_offset_s, r.x(), r.y(), r.z());
    std::printf("  murk - reference  time offset %+8.3f ms            rotation %.4f deg\n",
                1e3 * (c.time_offset_s - in.ref->mount.time_offset_s), RotationErrorDeg(c, *in.ref));
  }
  std::printf("  %d frame pairs, %d dropped (> 3 x RMS), RMS %.5f rad, %d iterations%s\n", c.pairs_used,
              c.pairs_dropped, c.rms_rad, c.iterations, c.converged ? "" : " (not converged)");
  std::printf("%s/report.html\n", out_dir.c_str());
}

}  // namespace

int CalibrateImu(const CalibrateOptions& o) {
  const ImuInputs in = ReadImuInputs(o);
  CameraViews v = DetectAll(o.dataset, in.camera, in.target);
  if (v.width != in.known.width || v.height != in.known.height)
    throw ConfigError(in.intrinsics_file + ": for " + std::to_string(in.known.width) + "x" +
                      std::to_string(in.known.height) + " images, those of " + in.folder + " are " +
                      std::to_string(v.width) + "x" + std::to_string(v.height));
  CheckViews(v, o, in.target);
  std::string views_csv;
  int poor = 0;
  const std::vector<CameraOrientation> orientations = TargetOrientations(v, in, views_csv, poor);
  const ImuCalibration c = CalibrateCameraImu(orientations, in.imu, in.folder);

  Eigen::Isometry3d T_BS = Eigen::Isometry3d::Identity();
  T_BS.linear() = c.R_B_C;
  T_BS.translation() = in.p_B_C;
  const CameraMount mount = drivers::MountFromTransform(T_BS);
  StagedFolder out(o.out_dir, "--out");
  drivers::WriteCameraSensorYaml((out.dir() / "sensor.yaml").string(), SensorYaml(in.known, T_BS, RateOf(v)),
                                 in.camera + ", murk calibrate imu: T_BS rotation and timeshift_cam_imu calibrated, "
                                             "its translation the dataset's",
                                 "timeshift_cam_imu: " + FormatDouble(-c.time_offset_s) + "\n");
  WriteText(out.dir() / "calibration.json",
            ImuJson(c, in, mount, v, orientations.size(), poor, o).dump(2) + "\n");
  WriteText(out.dir() / "rates.csv", RatesCsv(c));
  WriteText(out.dir() / "views.csv", views_csv);
  WriteReport(out.dir());
  out.Commit();
  PrintImu(c, in, mount, v, orientations.size(), poor, o.out_dir);
  return 0;
}

}  // namespace murk::calibration
