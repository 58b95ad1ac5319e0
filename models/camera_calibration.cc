#include "models/camera_calibration.h"

#include <algorithm>
#include <cmath>

namespace murk {

Eigen::Isometry3d CameraMount::T_B_C() const {
  Eigen::Matrix3d R0;
  R0.col(0) = -Eigen::Vector3d::UnitY();  // C's x in B
  R0.col(1) = -Eigen::Vector3d::UnitZ();  // C's y
  R0.col(2) = Eigen::Vector3d::UnitX();   // C's z, the optical axis
  const Eigen::Matrix3d R_mount =
      (Eigen::AngleAxisd(rotation_rpy_rad.z(), Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(rotation_rpy_rad.y(), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rotation_rpy_rad.x(), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_mount * R0;
  T.translation() = position_m;
  return T;
}

CameraCalibration BelievedCalibration(const CameraCalibration& truth, const CameraCalibrationError& error) {
  CameraCalibration c = truth;
  c.mount.rotation_rpy_rad += error.rotation_rpy_rad;
  c.mount.position_m += error.position_m;
  c.mount.time_offset_s += error.time_offset_s;
  c.intrinsics.fx *= 1.0 + error.focal_fraction;
  c.intrinsics.fy *= 1.0 + error.focal_fraction;
  c.intrinsics.cx += error.cx_px;
  c.intrinsics.cy += error.cy_px;
  return c;
}

}  // namespace murk
