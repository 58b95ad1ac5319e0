#include "calibration/target.h"

#include <Eigen/Dense>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <complex>
#include <cmath>
#include <cstdio>
#include <memory>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "models/params.h"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

namespace murk::calibration {
namespace {

// A target file with its path, for errors naming the file, line and key.
struct TargetFile {
  std::string path;
  YAML::Node root;

  [[noreturn]] void Fail(const std::string& key, const std::string& what, const YAML::Node& at) const {
    const std::string line = at.IsDefined() && at.Mark().line >= 0 ? ":" + std::to_string(at.Mark().line + 1) : "";
    throw ConfigError(path + line + ": " + key + ": " + what);
  }
  YAML::Node Required(const std::string& key) const {
    const YAML::Node n = root[key];
    if (!n) throw ConfigError(path + ": " + key + ": missing (target_type " + Text("target_type") + " needs it)");
    return n;
  }
  std::string Text(const std::string& key) const {
    const YAML::Node n = root[key];
    if (!n) throw ConfigError(path + ": " + key + ": missing");
    if (!n.IsScalar()) Fail(key, "expected a name", n);
    return n.as<std::string>();
  }
  double Positive(const std::string& key) const {
    const YAML::Node n = Required(key);
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(key, "expected a number, got '" + (n.IsScalar() ? n.Scalar() : std::string("a list or map")) + "'", n);
    }
    if (!(v > 0) || !std::isfinite(v)) Fail(key, "must be > 0, got " + n.Scalar(), n);
    return v;
  }
  int Count(const std::string& key, int at_least) const {
    const YAML::Node n = Required(key);
    const double v = Positive(key);
    if (v != std::floor(v) || v < at_least || v > 1000)
      Fail(key, "expected a whole number from " + std::to_string(at_least) + " to 1000, got " + n.Scalar(), n);
    return static_cast<int>(v);
  }
  // Keys the target type does not know are errors, as in murk's configs.
  void RejectUnknown(const std::vector<std::string>& known) const {
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(known.begin(), known.end(), key) == known.end())
        Fail(key, "unknown key for target_type " + Text("target_type"), kv.first);
    }
  }
};

}  // namespace

int Target::corner_count() const { return type == Type::kAprilGrid ? 4 * cols * rows : cols * rows; }

Eigen::Vector3d Target::Point(int id) const {
  if (type == Type::kCheckerboard) return {(id % cols) * col_spacing_m, (id / cols) * row_spacing_m, 0.0};
  const int tag = id / 4, j = id % 4;
  const double d = tag_size_m * (1.0 + tag_spacing), s = tag_size_m;
  const double x = (tag % cols) * d + ((j == 1 || j == 2) ? s : 0.0);
  const double y = (tag / cols) * d + ((j == 2 || j == 3) ? s : 0.0);
  return {x, y, 0.0};
}

double Target::FeatureSize() const {
  return type == Type::kAprilGrid ? tag_size_m : std::min(col_spacing_m, row_spacing_m);
}

std::string Target::Describe() const {
  char b[160];
  if (type == Type::kAprilGrid)
    std::snprintf(b, sizeof b, "aprilgrid %dx%d, tag %g m, spacing %g", cols, rows, tag_size_m, tag_spacing);
  else
    std::snprintf(b, sizeof b, "checkerboard %dx%d inner corners, %g x %g m", cols, rows, col_spacing_m, row_spacing_m);
  return b;
}

Target ReadTarget(const std::string& path) {
  TargetFile f{path, {}};
  try {
    f.root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot read the target file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!f.root.IsMap()) throw ConfigError(path + ":1: a target file must be a map of keys");
  Target t;
  const std::string type = f.Text("target_type");
  if (type == "aprilgrid") {
    f.RejectUnknown({"target_type", "tagCols", "tagRows", "tagSize", "tagSpacing"});
    t.type = Target::Type::kAprilGrid;
    t.cols = f.Count("tagCols", 1);
    t.rows = f.Count("tagRows", 1);
    t.tag_size_m = f.Positive("tagSize");
    t.tag_spacing = f.Positive("tagSpacing");
  } else if (type == "checkerboard") {
    f.RejectUnknown({"target_type", "targetCols", "targetRows", "rowSpacingMeters", "colSpacingMeters"});
    t.type = Target::Type::kCheckerboard;
    t.cols = f.Count("targetCols", 2);
    t.rows = f.Count("targetRows", 2);
    t.row_spacing_m = f.Positive("rowSpacingMeters");
    t.col_spacing_m = f.Positive("colSpacingMeters");
  } else {
    f.Fail("target_type", "'" + type + "': expected aprilgrid or checkerboard", f.root["target_type"]);
  }
  return t;
}

namespace {

// True when `c` is a saddle of the image, as every corner of an aprilgrid
// (a tag's corner touching a grid square) and of a checkerboard is.  On the
// circle of radius ρ around it, v(θ) ≈ m + a·cos(2θ − φ): with the Fourier
// coefficients c_n = (1/K) Σ_k v(θ_k) e^{−i n θ_k} over K samples, a saddle
// has |c₂| ≥ 2|c₁|, a peak-to-peak 4|c₂| of at least `min_contrast`, and v
// crosses the midpoint of its range four times.  A point near an edge
// (v ≈ m + a·cos(θ − φ)) or inside a blob fails: a corner libapriltag
// fitted to a tag merged with a grid square lies inside the square, near
// its edge (on EuRoC: |c₁| 6–32, |c₂| 1–7 there; 3–4 and 53–57 at the
// true corner beside it).
bool IsSaddle(const cv::Mat& grey, const cv::Point2f& c, double radius, double min_contrast) {
  constexpr int kSamples = 32;
  std::array<double, kSamples> v{};
  std::complex<double> c1, c2;
  for (int k = 0; k < kSamples; ++k) {
    const double theta = 2 * M_PI * k / kSamples;
    const cv::Point2f at(static_cast<float>(c.x + radius * std::cos(theta)),
                         static_cast<float>(c.y + radius * std::sin(theta)));
    cv::Mat value;  // the bilinear grey value there
    cv::getRectSubPix(grey, cv::Size(1, 1), at, value, CV_32F);
    v[k] = value.at<float>(0, 0);
    c1 += v[k] * std::polar(1.0 / kSamples, -theta);
    c2 += v[k] * std::polar(1.0 / kSamples, -2 * theta);
  }
  if (std::abs(c2) < 2 * std::abs(c1) || 4 * std::abs(c2) < min_contrast) return false;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const double mid = (*hi + *lo) / 2;
  int crossings = 0;
  for (int k = 0; k < kSamples; ++k) crossings += (v[k] > mid) != (v[(k + 1) % kSamples] > mid);
  return crossings == 4;
}

// Sub-pixel refinement of `uv` in place; false for corners it moved too far
// and for corners that are not saddles (IsSaddle).
std::vector<bool> RefineCorners(const cv::Mat& grey, std::vector<cv::Point2f>& uv, const DetectionParams& p) {
  const std::vector<cv::Point2f> before = uv;
  cv::cornerSubPix(grey, uv, cv::Size(p.subpix_half_window_px, p.subpix_half_window_px), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
  std::vector<bool> ok(uv.size());
  for (std::size_t i = 0; i < uv.size(); ++i) {
    const cv::Point2f d = uv[i] - before[i];
    ok[i] = std::hypot(d.x, d.y) <= p.max_subpix_shift_px && uv[i].x >= p.border_px && uv[i].y >= p.border_px &&
            uv[i].x <= grey.cols - 1 - p.border_px && uv[i].y <= grey.rows - 1 - p.border_px &&
            IsSaddle(grey, uv[i], p.saddle_radius_px, p.min_saddle_contrast);
  }
  return ok;
}

Detection DetectAprilGrid(const Target& target, const cv::Mat& grey, const DetectionParams& p) {
  // Kalibr's AprilGrid tags have a black border two bits wide where
  // libapriltag's tag36h11 has one: widen the family's geometry (the outer
  // black edge spans 10 bits, the data bits move in by one).
  apriltag_family_t* family = tag36h11_create();
  family->width_at_border = 10;
  family->total_width = 12;
  for (uint32_t i = 0; i < family->nbits; ++i) {
    family->bit_x[i] += 1;
    family->bit_y[i] += 1;
  }
  apriltag_detector_t* detector = apriltag_detector_create();
  apriltag_detector_add_family(detector, family);
  detector->nthreads = 1;

  // Tag corners p[0..3] wrap counter-clockwise from the tag's bottom left,
  // the order of Kalibr's corner ids 4i + j.  The grid's small black
  // squares make libapriltag's quad fit miss different tags at different
  // decimations and growths (see Detect): the union over them, each tag
  // from the first pass that finds it (cornerSubPix refines all).
  const int tags = target.cols * target.rows;
  std::vector<bool> have(static_cast<std::size_t>(tags), false);
  int found_tags = 0;
  std::vector<int> ids;
  std::vector<cv::Point2f> uv;
  for (const int growth : p.apriltag_white_growth_px) {
    if (found_tags == tags) break;
    cv::Mat grown;  // a new buffer: `grey` is refined on below, and it is the caller's
    if (growth > 0)
      cv::dilate(grey, grown, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * growth + 1, 2 * growth + 1)));
    else
      grown = grey;
    image_u8_t image{grown.cols, grown.rows, static_cast<int32_t>(grown.step), grown.data};
    for (const float decimation : p.apriltag_decimations) {
      detector->quad_decimate = decimation;
      zarray_t* found = apriltag_detector_detect(detector, &image);
      for (int k = 0; k < zarray_size(found); ++k) {
        apriltag_detection_t* det = nullptr;
        zarray_get(found, k, &det);
        if (det->id >= tags || det->hamming > 0 || have[static_cast<std::size_t>(det->id)]) continue;
        have[static_cast<std::size_t>(det->id)] = true;
        ++found_tags;
        std::vector<Eigen::Vector2d> quad;
        for (int j = 0; j < 4; ++j) quad.emplace_back(det->p[j][0], det->p[j][1]);
        if (growth > 0) quad = GrowQuad(quad, growth);
        for (int j = 0; j < 4; ++j) {
          ids.push_back(4 * det->id + j);
          uv.emplace_back(static_cast<float>(quad[j].x()), static_cast<float>(quad[j].y()));
        }
      }
      apriltag_detections_destroy(found);
    }
  }
  apriltag_detector_destroy(detector);
  tag36h11_destroy(family);

  Detection d;
  if (found_tags < p.min_tags) return d;
  const std::vector<bool> ok = RefineCorners(grey, uv, p);
  for (std::size_t i = 0; i < uv.size(); ++i) {
    if (!ok[i]) continue;
    d.ids.push_back(ids[i]);
    d.uv.emplace_back(uv[i].x, uv[i].y);
  }
  return d;
}

Detection DetectCheckerboard(const Target& target, const cv::Mat& grey, const DetectionParams& p) {
  std::vector<cv::Point2f> uv;
  Detection d;
  if (!cv::findChessboardCorners(grey, cv::Size(target.cols, target.rows), uv,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
    return d;
  const std::vector<bool> ok = RefineCorners(grey, uv, p);
  for (std::size_t i = 0; i < uv.size(); ++i)
    if (!ok[i]) return d;  // a board is all its corners or none (its ids follow the order)
  for (std::size_t i = 0; i < uv.size(); ++i) {
    d.ids.push_back(static_cast<int>(i));
    d.uv.emplace_back(uv[i].x, uv[i].y);
  }
  return d;
}

}  // namespace

std::vector<Eigen::Vector2d> GrowQuad(const std::vector<Eigen::Vector2d>& quad, double r) {
  const std::size_t n = quad.size();
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& q : quad) centre += q / static_cast<double>(n);
  // Edge e runs from corner e to corner e + 1; its moved line is normal[e]·x = offset[e].
  std::vector<Eigen::Vector2d> normal(n);
  std::vector<double> offset(n);
  for (std::size_t e = 0; e < n; ++e) {
    const Eigen::Vector2d a = quad[e], d = (quad[(e + 1) % n] - a).normalized();
    Eigen::Vector2d m(d.y(), -d.x());
    if (m.dot(a - centre) < 0) m = -m;
    normal[e] = m;
    offset[e] = m.dot(a) + r * (std::abs(m.x()) + std::abs(m.y()));
  }
  std::vector<Eigen::Vector2d> grown(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t before = (i + n - 1) % n;
    Eigen::Matrix2d lines;
    lines << normal[before].transpose(), normal[i].transpose();
    grown[i] = lines.inverse() * Eigen::Vector2d(offset[before], offset[i]);
  }
  return grown;
}

double Spread(const Target& target, const Detection& d) {
  if (d.size() < 3) return 0;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const int id : d.ids) mean += target.Point(id).head<2>() / static_cast<double>(d.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const int id : d.ids) {
    const Eigen::Vector2d q = target.Point(id).head<2>() - mean;
    scatter += q * q.transpose() / static_cast<double>(d.size());
  }
  return std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(scatter).eigenvalues()(0)));
}

Detection Detect(const Target& target, const cv::Mat& grey, const DetectionParams& params) {
  if (grey.type() != CV_8UC1) throw std::logic_error("calibration::Detect: expected an 8-bit grey image");
  Detection d = target.type == Target::Type::kAprilGrid ? DetectAprilGrid(target, grey, params)
                                                        : DetectCheckerboard(target, grey, params);
  if (Spread(target, d) < params.min_spread * target.FeatureSize()) return {};
  return d;
}

}  // namespace murk::calibration
