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

namespace murk::calibrate {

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
  int subpix_half_window_px{3};   // cv::cornerSubPix window (2·h+1)²
  double max_subpix_shift_px{1.5};  // a corner moved further by refinement is dropped
  double border_px{4.0};          // corners nearer the image edge are dropped
};

/// Finds `target` in the 8-bit grey image `grey`; an empty Detection when it is
/// not (or too little of it is) seen.  AprilGrid: libapriltag's tag36h11
/// detector (its geometry widened to Kalibr's two-bit black border; the
/// union over `apriltag_decimations`), then each tag corner refined by
/// cv::cornerSubPix.  Checkerboard:
/// cv::findChessboardCorners and cv::cornerSubPix (all corners or none).
Detection Detect(const Target& target, const cv::Mat& grey, const DetectionParams& params = {});

}  // namespace murk::calibrate
