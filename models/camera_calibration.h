// A camera's calibration: what anything that uses its images must know of
// it (size and lens, where it sits on the body, its rate and its clock),
// apart from how the image is formed (models/camera_rig.h, the simulator's
// business).  The filter reads a RigCalibration; in simulation it is the
// true rig plus the scenario's calibration errors (BelievedCalibration),
// on hardware it comes from the calibration files.
#pragma once

#include <Eigen/Geometry>

#include "models/camera_model.h"
#include "models/messages.h"
#include "models/params.h"

namespace murk {

/// Where a camera sits on the body: p_B_C and R_B_C = R_z(yaw)·R_y(pitch)·R_x(roll)·R_B_C0,
/// where R_B_C0 looks along B's x axis (C's z = B's x, C's x = −B's y, C's y = −B's z).
/// Positive pitch tips the camera down.
struct CameraMount {
  Eigen::Vector3d position_m{0.12, 0.0, -0.05};
  Eigen::Vector3d rotation_rpy_rad{0.0, 0.0, 0.0};
  double time_offset_s{0.0};  // stamp − true exposure time: a camera that stamps late has > 0

  template <class V>
  void Visit(V& v) {
    v("position_m", position_m);
    v("rotation_rpy_rad", rotation_rpy_rad, InRange(-M_PI, M_PI));
    v("time_offset_s", time_offset_s, InRange(-0.5, 0.5));
  }

  Eigen::Isometry3d T_B_C() const;
};

struct CameraCalibration {
  bool enabled{true};
  double rate_hz{20.0};
  CameraIntrinsics intrinsics;
  CameraMount mount;

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled);
    v("rate_hz", rate_hz, InRange(0.1, 1000.0));
    v("intrinsics", intrinsics);
    v("mount", mount);
  }
};

struct RigCalibration {
  CameraCalibration visible;
  CameraCalibration thermal;

  const CameraCalibration& operator[](CameraId c) const { return c == CameraId::kThermal ? thermal : visible; }
};

/// A calibration's error: believed − true, for `sensors.calibration_error`.
/// The believed camera has
///   mount rotation (roll, pitch, yaw) + rotation_rpy_rad (≈ a rotation of
///   |rotation_rpy_rad| rad for small errors), mount position + position_m,
///   f_x, f_y · (1 + focal_fraction), (c_x, c_y) + (cx_px, cy_px),
///   time offset + time_offset_s.
/// A camera that stamps its frames 15 ms late, believed to stamp on time,
/// has a true time_offset_s of 0.015 and an error of −0.015.
struct CameraCalibrationError {
  Eigen::Vector3d rotation_rpy_rad{Eigen::Vector3d::Zero()};
  Eigen::Vector3d position_m{Eigen::Vector3d::Zero()};
  double focal_fraction{0.0};
  double cx_px{0.0};
  double cy_px{0.0};
  double time_offset_s{0.0};

  template <class V>
  void Visit(V& v) {
    v("rotation_rpy_rad", rotation_rpy_rad, InRange(-0.5, 0.5));
    v("position_m", position_m, InRange(-0.5, 0.5));
    v("focal_fraction", focal_fraction, InRange(-0.5, 0.5));
    v("cx_px", cx_px, InRange(-100.0, 100.0));
    v("cy_px", cy_px, InRange(-100.0, 100.0));
    v("time_offset_s", time_offset_s, InRange(-0.5, 0.5));
  }
};

struct CalibrationErrorParams {
  CameraCalibrationError visible;
  CameraCalibrationError thermal;
  // The filter's IMU noise densities and random walks: the true ones × this.
  double imu_noise_scale{1.0};

  template <class V>
  void Visit(V& v) {
    v("visible", visible);
    v("thermal", thermal);
    v("imu_noise_scale", imu_noise_scale, InRange(0.01, 100.0));
  }
};

/// The camera `truth` believed with `error` (CameraCalibrationError's rules).
CameraCalibration BelievedCalibration(const CameraCalibration& truth, const CameraCalibrationError& error);

}  // namespace murk
