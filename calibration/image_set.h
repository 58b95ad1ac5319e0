// The images of one camera in a calibration dataset, in one of two layouts:
//   an image folder:  DATASET/camN/*.jpg|*.png (one folder per camera; images
//                     of different cameras with the same file name were taken
//                     at the same instant);
//   an EuRoC ASL dataset: DATASET/mav0/camN/ (or DATASET/camN/) with data.csv
//                     ("#timestamp [ns],filename") and data/ (the timestamp
//                     pairs the cameras).
// Errors: ConfigError naming the folder or the file and line.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace murk::calibration {

/// One image: `key` pairs it with the other cameras' (file stem or timestamp).
struct ImageFile {
  std::string key;
  std::string path;
  std::optional<std::int64_t> stamp_ns;  // an EuRoC dataset's data.csv stamp (none in an image folder)
};

/// The images of `camera` in `dataset`, in time (or name) order; at least one.
std::vector<ImageFile> ListImages(const std::string& dataset, const std::string& camera);

/// An image as the 8-bit grey the detectors take; empty when it cannot be
/// read.  8-bit grey as it is, colour converted to grey, 16-bit grey (a
/// thermal camera's raw counts, as murk records them) by StretchToGrey8:
/// OpenCV's own conversion keeps the top 8 bits of 16, which leaves a
/// 14-bit camera's scene a few grey levels.
cv::Mat ReadGrey8(const std::string& path);

/// A 16-bit grey image of LWIR counts as the negative 8-bit image the
/// detectors take: stretched linearly, its 99.5 % quantile (warm) to 0 and
/// its 0.5 % quantile (cool) to 255, each image its own stretch (an FFC or
/// drift moves the counts, not the pattern).  Negative because a heated
/// target's pattern, black in the visible (paint, ε ≈ 0.95), is its warm,
/// bright part in the LWIR, while libapriltag and Kalibr's layout expect
/// black tags on white.
cv::Mat StretchToGrey8(const cv::Mat& counts);

/// The camera's folder in `dataset` ("DATASET/mav0/cam0" or "DATASET/cam0"), for messages.
std::string CameraFolder(const std::string& dataset, const std::string& camera);

}  // namespace murk::calibration
