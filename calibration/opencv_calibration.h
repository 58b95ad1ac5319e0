// OpenCV's calibration (Zhang's method and its Levenberg–Marquardt
// refinement, cv::calibrateCamera) on murk's detections: the starting point
// of murk's own problem and the figures it is compared with.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "calibration/rig_calibration.h"
#include "calibration/target.h"

namespace murk::calibration {

struct OpenCvCalibration {
  CameraParams camera;                 // radtan k1, k2, p1, p2 (k3 fixed at 0)
  std::vector<Eigen::Isometry3d> T_C_T;  // per view: the target in the camera
  double rms_px{0.0};                  // cv::calibrateCamera's RMS reprojection error
};

/// cv::calibrateCamera with CALIB_FIX_K3 on `views` (each at least 4
/// corners) of a width × height camera.
OpenCvCalibration CalibrateWithOpenCv(const Target& target, const std::vector<Detection>& views, int width,
                                      int height);

}  // namespace murk::calibration
