// The images of one camera in a calibration dataset, in one of two layouts:
//   an image folder:  DATASET/camN/*.jpg|*.png (one folder per camera; images
//                     of different cameras with the same file name were taken
//                     at the same instant);
//   an EuRoC ASL dataset: DATASET/mav0/camN/ (or DATASET/camN/) with data.csv
//                     ("#timestamp [ns],filename") and data/ (the timestamp
//                     pairs the cameras).
// Errors: ConfigError naming the folder or the file and line.
#pragma once

#include <string>
#include <vector>

namespace murk::calibrate {

/// One image: `key` pairs it with the other cameras' (file stem or timestamp).
struct ImageFile {
  std::string key;
  std::string path;
};

/// The images of `camera` in `dataset`, in time (or name) order; at least one.
std::vector<ImageFile> ListImages(const std::string& dataset, const std::string& camera);

/// The camera's folder in `dataset` ("DATASET/mav0/cam0" or "DATASET/cam0"), for messages.
std::string CameraFolder(const std::string& dataset, const std::string& camera);

}  // namespace murk::calibrate
