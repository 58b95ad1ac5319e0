// Calibration targets: Kalibr's target files, the target's points in its
// own frame T, and finding them in an image.
//
// Target frame T: origin at the first corner, x along the columns, y along
// the rows, z = x × y (the board lies in z = 0).
//
//   aprilgrid (target_type: aprilgrid; tagCols, tagRows, tagSize [m],
//     tagSpacing [fraction of tagSize]): tags of family 36h11, tag id i at
//     row r = i / tagCols, column c = i % tagCols, pitch
//     d = tagSize·(1 + tagSpacing).  Its four corners, counter-clockwise
//     from the bottom left as Kalibr numbers them (corner id 4i + j):
//       j = 0: (c·d, r·d),  1: (c·d + s, r·d),  2: (c·d + s, r·d + s),  3: (c·d, r·d + s),
//     with s = tagSize.
//   checkerboard (target_type: checkerboard; targetCols, targetRows: inner
//     corners; colSpacingMeters, rowSpacingMeters): corner id
//     k = r·targetCols + c at (c·colSpacing, r·rowSpacing).
//
// Errors in a target file: ConfigError "FILE:LINE: KEY: what" ("FILE: KEY:
// missing" for a missing key).
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace murk::calibration {

/// A target as its file describes it.
struct Target {
  enum class Type { kAprilGrid, kCheckerboard };
  Type type{Type::kAprilGrid};
  int cols{6};                  // aprilgrid: tagCols; checkerboard: targetCols (inner corners)
  int rows{6};                  // aprilgrid: tagRows; checkerboard: targetRows
  double tag_size_m{0.088};     // aprilgrid
  double tag_spacing{0.3};      // aprilgrid: gap / tagSize
  double col_spacing_m{0.05};   // checkerboard
  double row_spacing_m{0.05};   // checkerboard

  /// Number of corner ids: 4·cols·rows (aprilgrid) or cols·rows (checkerboard).
  int corner_count() const;
  /// p_T of corner `id` (see the file comment); id in [0, corner_count()).
  Eigen::Vector3d Point(int id) const;
  /// The size of the target's pattern [m]: tagSize, or the smaller spacing.
  double FeatureSize() const;
  /// Short description, e.g. "aprilgrid 6x6, tag 0.088 m, spacing 0.3".
  std::string Describe() const;
};

/// Reads a Kalibr target file; ConfigError naming file, line and key.
Target ReadTarget(const std::string& path);

/// The target corners found in one image: ids[i] observed at uv[i] (pixels,
/// OpenCV convention: integer values at pixel centres).
struct Detection {
  std::vector<int> ids;
  std::vector<Eigen::Vector2d> uv;
  std::size_t size() const { return ids.size(); }
};

struct DetectionParams {
  int min_tags{4};                // aprilgrid: fewer tags → no detection
  std::vector<float> apriltag_decimations{1.0f, 2.0f, 3.0f};  // aprilgrid: libapriltag's quad_decimate, each tried
  std::vector<int> apriltag_white_growth_px{1, 0};  // aprilgrid: white grown by r px (a (2r+1)² max filter), each tried
  int subpix_half_window_px{3};   // cv::cornerSubPix window (2·h+1)²
  double max_subpix_shift_px{1.5};  // a corner moved further by refinement is dropped
  double border_px{4.0};          // corners nearer the image edge are dropped (≥ saddle_radius_px + 1)
  double saddle_radius_px{3.0};   // a corner is kept if the circle of this radius around it shows a saddle
  double min_saddle_contrast{16.0};  // grey levels between that circle's darkest and lightest
  double min_spread{0.25};        // fewer: Spread below this many FeatureSize() → no detection
};

/// The quad whose edges lie `r` px outside those of `quad` (convex, corners
/// in order) as a (2r+1)² max filter moves them: an edge with outward unit
/// normal n moves by h(n) = r·(|n_x| + |n_y|), the support function of the
/// square [−r, r]², so each edge line n·x = c becomes n·x = c + h(n) and
/// each corner is the intersection of its two edges' moved lines.  Corner
/// i joins the edges (i−1, i) and (i, i+1).  An axis-aligned square's
/// corners move by (±r, ±r); a diamond's, by 2r along its axes.
std::vector<Eigen::Vector2d> GrowQuad(const std::vector<Eigen::Vector2d>& quad, double r);

/// How far the corners of `d` reach across the target plane [m]: the
/// standard deviation of their points p_T along the direction they spread
/// least (the square root of the smaller eigenvalue of their 2 × 2
/// scatter).  0 for collinear corners, whose view fixes no homography.
double Spread(const Target& target, const Detection& d);

/// Finds `target` in the 8-bit grey image `grey`; an empty Detection when it is
/// not (or too little of it is) seen: fewer than `min_tags` tags, or corners
/// whose Spread is below `min_spread` × FeatureSize() (a row of tags cut by
/// the image edge down to their lower corners, all on one line).  AprilGrid: libapriltag's tag36h11
/// detector (its geometry widened to Kalibr's two-bit black border), over
/// `apriltag_white_growth_px` × `apriltag_decimations`, each tag from the
/// first pass that finds it.  An aprilgrid's small corner squares touch its
/// tags' corners, so in a sharp image a tag's black border and its four
/// squares are one dark region and libapriltag fits no quad to it; growing
/// the white by a pixel parts them.  A tag found on the grown image has its
/// corners moved back out by GrowQuad.  Each tag corner is then refined on
/// `grey` by cv::cornerSubPix and kept if it is a saddle of the image (dark,
/// light, dark, light around it), as every true corner is.  Checkerboard:
/// cv::findChessboardCorners and cv::cornerSubPix (all corners or none).
Detection Detect(const Target& target, const cv::Mat& grey, const DetectionParams& params = {});

}  // namespace murk::calibration
