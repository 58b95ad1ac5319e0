// `murk calibrate intrinsics`, `stereo` and `imu`: detect the target
// in a dataset's images, start from OpenCV's calibration, solve murk's
// problem (rig_calibration.h), and write a folder (written whole or not at
// all) with:
//   sensor.yaml (intrinsics; camN/sensor.yaml for stereo): EuRoC/Kalibr
//     convention, T_BS the identity (stereo: the body frame is cam0's, so
//     cam1's T_BS is T_C0_C1);
//   calibration.json: intrinsics [fu, fv, cu, cv], distortion, sigma (1σ of
//     each, same order), rms_px, views_used, the outliers per view, OpenCV's
//     figures, and for stereo the rotation [deg], translation [m] and
//     baseline [m] of T_C0_C1 with their 1σ;
//   views.csv, residuals.csv, and report.html with its plots
//     (tools/calibration_report.py: residual scatter, corner coverage) and
//     worst_view_N.png (the views with the largest RMS, errors ×20).
// `murk calibrate imu` (imu_calibration.h) writes sensor.yaml with the
// camera's intrinsics (from --intrinsics), T_BS (the calibrated rotation;
// the translation is the dataset's sensor.yaml's, not calibrated) and
// timeshift_cam_imu; calibration.json (R_B_C, rotation_rpy_rad as murk's
// CameraMount has it, time_offset_s, their 1σ, the gyro bias, the first
// guesses, the RMS); rates.csv (the camera's rates in the IMU frame against
// the gyro's, at the solution); views.csv (per view: corners, outliers,
// pose RMS, used) and report.html with rates.png.
// Bad input (no detections, too few views, a broken target file, coverage
// too thin to determine the parameters) throws ConfigError before anything
// is written.
#pragma once

#include <string>
#include <vector>

#include "models/camera_model.h"

namespace murk::calibration {

struct CalibrateOptions {
  std::string dataset;
  std::vector<std::string> cameras;      // intrinsics: one; stereo: two
  std::string target_file;
  DistortionModel model{DistortionModel::kRadTan};
  std::string out_dir;                   // the folder to write (must not exist)
  std::vector<std::string> references;   // optional sensor.yaml per camera, to print the differences
  std::string intrinsics_file;           // imu: calibration.json or sensor.yaml ("": the dataset's camN/sensor.yaml)
  int min_views{8};                      // views with the target, at least
  double min_coverage{0.3};              // fraction of a 12×8 grid of image cells with corners, at least
  int min_orientations{3};               // views at orientations > 5° apart, at least
  double max_relative_focal_sigma{0.01};  // σ(fu)/fu above: the views do not determine the camera
};

/// `murk calibrate intrinsics`: 0, or ConfigError on bad input.
int CalibrateIntrinsics(const CalibrateOptions& options);
/// `murk calibrate stereo`: 0, or ConfigError on bad input.
int CalibrateStereo(const CalibrateOptions& options);
/// `murk calibrate imu`: 0, or ConfigError on bad input.
int CalibrateImu(const CalibrateOptions& options);

}  // namespace murk::calibration
