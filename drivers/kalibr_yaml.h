// Sensor calibration files in the EuRoC / Kalibr convention (`sensor.yaml`
// of an ASL dataset's sensor folder):
//   camera: T_BS (4×4, the sensor in the body frame: p_B = T_BS·p_S),
//           rate_hz, resolution [w, h], camera_model pinhole,
//           intrinsics [fu, fv, cu, cv], distortion_model radial-tangential
//           (or radtan; distortion_coefficients [k1, k2, p1, p2]) or
//           equidistant ([k1, k2, k3, k4]): models/camera_model.h's two;
//   imu:    rate_hz, gyroscope_noise_density [rad/s/√Hz],
//           gyroscope_random_walk [rad/s²/√Hz], accelerometer_noise_density
//           [m/s²/√Hz], accelerometer_random_walk [m/s³/√Hz].
//   optional, Kalibr's camchain key: timeshift_cam_imu [s] (t_imu = t_cam +
//           shift, so murk's time_offset_s = −shift; 0 when absent);
//           murk_mount {position_m, rotation_rpy_rad}: the mount exactly,
//           as murk's recordings carry it (it must agree with T_BS).
// The body frame B is the IMU's (EuRoC: T_BS of imu0 is the identity).  A
// camera's T_BS becomes murk's CameraMount: position = its translation,
// and the rotation_rpy_rad with R_z(y)·R_y(p)·R_x(r)·R_B_C0 = R_BS.
// Errors: ConfigError "FILE:LINE: KEY: what" (FILE: KEY when it is missing).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "models/camera_calibration.h"
#include "models/imu_spec.h"

namespace murk::drivers {

CameraCalibration ReadCameraSensorYaml(const std::string& path);
/// sensor.yaml's distortion_model: "radial-tangential" or "equidistant".
std::string SensorYamlDistortionName(DistortionModel m);
ImuNoiseParams ReadImuSensorYaml(const std::string& path);

/// A pinhole camera with any of Kalibr's distortion models, as sensor.yaml
/// holds it: distortion_model "radial-tangential" (k1, k2, p1, p2) or
/// "equidistant" (k1..k4); what a calibration writes.
struct SensorYamlCamera {
  Eigen::Isometry3d T_BS{Eigen::Isometry3d::Identity()};
  double rate_hz{20.0};
  int width{0}, height{0};
  std::array<double, 4> intrinsics{};  // fu, fv, cu, cv [px]
  std::string distortion_model{"radial-tangential"};
  std::vector<double> distortion_coefficients;
};

/// Writes `c` as a sensor.yaml (numbers to 17 significant digits), `extra`
/// (YAML lines) appended.  ReadCameraSensorYaml takes it back.
void WriteCameraSensorYaml(const std::string& path, const SensorYamlCamera& c, const std::string& comment,
                           const std::string& extra = "");

/// The other way: `c` (enabled) and `imu` as sensor.yaml files the readers
/// take back, numbers to 17 significant digits: intrinsics, rate and
/// noise come back exactly, and the mount (murk_mount).
void WriteCameraSensorYaml(const std::string& path, const CameraCalibration& c, const std::string& comment);
void WriteImuSensorYaml(const std::string& path, const ImuNoiseParams& imu, const std::string& comment);

/// The CameraMount whose T_B_C() is T (a proper rotation, checked).
CameraMount MountFromTransform(const Eigen::Isometry3d& T_B_C);

}  // namespace murk::drivers
