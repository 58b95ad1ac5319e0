#include "drivers/kalibr_yaml.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "models/output_folder.h"
#include "models/params.h"

namespace murk::drivers {
namespace {

// A sensor.yaml with its path, for errors that name the file and line.
struct SensorFile {
  std::string path;
  YAML::Node root;

  [[noreturn]] void Fail(const std::string& key, const std::string& what, const YAML::Node& at = YAML::Node()) const {
    const std::string line = at.IsDefined() && at.Mark().line >= 0 ? ":" + std::to_string(at.Mark().line + 1) : "";
    throw ConfigError(path + line + ": " + key + ": " + what);
  }
  YAML::Node Required(const std::string& key) const {
    const YAML::Node n = root[key];
    if (!n) Fail(key, "missing");
    return n;
  }
  double Number(const YAML::Node& n, const std::string& key) const {
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) Fail(key, "not a finite number", n);
      return v;
    } catch (const YAML::Exception&) {
      Fail(key, "expected a number", n);
    }
  }
  double Positive(const std::string& key) const {
    const YAML::Node n = Required(key);
    const double v = Number(n, key);
    if (!(v > 0)) Fail(key, "must be > 0", n);
    return v;
  }
  std::vector<double> Numbers(const YAML::Node& n, const std::string& key, std::size_t count) const {
    if (!n.IsSequence() || n.size() != count) Fail(key, "expected a list of " + std::to_string(count) + " numbers", n);
    std::vector<double> v;
    for (std::size_t i = 0; i < count; ++i) v.push_back(Number(n[i], key));
    return v;
  }
  std::string Text(const std::string& key) const {
    const YAML::Node n = Required(key);
    if (!n.IsScalar()) Fail(key, "expected a name", n);
    return n.as<std::string>();
  }
};

// OpenCV writes "%YAML:1.0" as the first line, which is not a YAML
// directive; it is dropped (the line kept empty, so lines still count).
SensorFile Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot read the sensor calibration");
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  if (s.rfind("%YAML:", 0) == 0) s = s.substr(s.find('\n') == std::string::npos ? s.size() : s.find('\n'));
  try {
    SensorFile f{path, YAML::Load(s)};
    if (!f.root.IsMap()) throw ConfigError(path + ":1: a sensor.yaml must be a map of keys");
    return f;
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

Eigen::Isometry3d Transform(const SensorFile& f) {
  const YAML::Node t = f.Required("T_BS");
  const YAML::Node data = t.IsMap() ? t["data"] : t;
  if (!data) f.Fail("T_BS.data", "missing", t);
  const std::vector<double> v = f.Numbers(data, "T_BS.data", 16);
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = v[static_cast<std::size_t>(4 * r + c)];
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0 ||
      M.row(3).transpose() != Eigen::Vector4d(0, 0, 0, 1))
    f.Fail("T_BS", "not a rigid transform (its rotation must be orthonormal, det +1, last row 0 0 0 1)", data);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

}  // namespace

CameraMount MountFromTransform(const Eigen::Isometry3d& T_B_C) {
  CameraMount m;
  m.position_m = T_B_C.translation();
  m.rotation_rpy_rad.setZero();
  const Eigen::Matrix3d R0 = m.T_B_C().linear();  // R_B_C0
  const Eigen::Matrix3d R = T_B_C.linear() * R0.transpose();  // R_z(y)·R_y(p)·R_x(r)
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  if (std::abs(R(2, 0)) < 1.0 - 1e-9) {
    m.rotation_rpy_rad = Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
  } else {  // pitch ±90°: only yaw ∓ roll is defined; take roll = 0
    m.rotation_rpy_rad = Eigen::Vector3d(0.0, pitch, std::atan2(-R(0, 1), R(1, 1)));
  }
  if (!m.T_B_C().linear().isApprox(T_B_C.linear(), 1e-9))
    throw std::logic_error("MountFromTransform: the angles do not rebuild the rotation");
  return m;
}

std::string SensorYamlDistortionName(DistortionModel m) {
  return m == DistortionModel::kRadTan ? "radial-tangential" : "equidistant";
}

CameraCalibration ReadCameraSensorYaml(const std::string& path) {
  const SensorFile f = Load(path);
  CameraCalibration c;
  c.enabled = true;
  c.rate_hz = f.Positive("rate_hz");
  const std::vector<double> res = f.Numbers(f.Required("resolution"), "resolution", 2);
  if (res[0] < 16 || res[1] < 16 || res[0] != std::floor(res[0]) || res[1] != std::floor(res[1]))
    f.Fail("resolution", "expected [width, height] in whole pixels, at least 16", f.root["resolution"]);
  c.intrinsics.width = static_cast<int>(res[0]);
  c.intrinsics.height = static_cast<int>(res[1]);
  const std::string model = f.Text("camera_model");
  if (model != "pinhole") f.Fail("camera_model", "'" + model + "': murk's camera model is pinhole", f.root["camera_model"]);
  const std::vector<double> k = f.Numbers(f.Required("intrinsics"), "intrinsics", 4);
  if (!(k[0] > 0 && k[1] > 0)) f.Fail("intrinsics", "fu and fv must be > 0", f.root["intrinsics"]);
  c.intrinsics.fx = k[0];
  c.intrinsics.fy = k[1];
  c.intrinsics.cx = k[2];
  c.intrinsics.cy = k[3];
  const std::string distortion = f.Text("distortion_model");
  if (distortion == "radial-tangential" || distortion == "radtan") {
    c.intrinsics.distortion = DistortionModel::kRadTan;
  } else if (distortion == "equidistant") {
    c.intrinsics.distortion = DistortionModel::kEquidistant;
  } else {
    f.Fail("distortion_model", "'" + distortion + "': expected radial-tangential (radtan) or equidistant",
           f.root["distortion_model"]);
  }
  const std::vector<double> d = f.Numbers(f.Required("distortion_coefficients"), "distortion_coefficients", 4);
  c.intrinsics.SetCoefficients({d[0], d[1], d[2], d[3]});
  c.mount = MountFromTransform(Transform(f));
  if (const YAML::Node m = f.root["murk_mount"]) {
    // murk's own recordings: the mount's angles as the simulator's rig had
    // them (T_BS rebuilt from them is equal only to rounding, and a replay
    // must run on exactly the numbers the flight's filter had).
    if (!m.IsMap()) f.Fail("murk_mount", "expected {position_m: [x, y, z], rotation_rpy_rad: [r, p, y]}", m);
    CameraMount exact;
    const std::vector<double> p = f.Numbers(m["position_m"], "murk_mount.position_m", 3);
    const std::vector<double> r = f.Numbers(m["rotation_rpy_rad"], "murk_mount.rotation_rpy_rad", 3);
    exact.position_m = Eigen::Vector3d(p[0], p[1], p[2]);
    exact.rotation_rpy_rad = Eigen::Vector3d(r[0], r[1], r[2]);
    if (!exact.T_B_C().isApprox(c.mount.T_B_C(), 1e-9))
      f.Fail("murk_mount", "disagrees with T_BS (edit both, or delete murk_mount)", m);
    c.mount = exact;
  }
  if (const YAML::Node shift = f.root["timeshift_cam_imu"]) {
    c.mount.time_offset_s = -f.Number(shift, "timeshift_cam_imu");
    if (std::abs(c.mount.time_offset_s) > 0.5) f.Fail("timeshift_cam_imu", "must lie in [-0.5, 0.5] s", shift);
  }
  return c;
}

ImuNoiseParams ReadImuSensorYaml(const std::string& path) {
  const SensorFile f = Load(path);
  const Eigen::Isometry3d T = Transform(f);
  if (!T.isApprox(Eigen::Isometry3d::Identity(), 1e-9))
    f.Fail("T_BS", "the IMU defines the body frame: its T_BS must be the identity", f.root["T_BS"]);
  ImuNoiseParams imu;
  imu.rate_hz = f.Positive("rate_hz");
  imu.gyro_noise_density_rad_s_rthz = f.Positive("gyroscope_noise_density");
  imu.gyro_random_walk_rad_s2_rthz = f.Positive("gyroscope_random_walk");
  imu.accel_noise_density_m_s2_rthz = f.Positive("accelerometer_noise_density");
  imu.accel_random_walk_m_s3_rthz = f.Positive("accelerometer_random_walk");
  return imu;
}

namespace {

std::string Number(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// T_BS as the reader takes it: a 4×4 row-major matrix.
std::string TransformYaml(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d M = T.matrix();
  std::string s = "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) s += Number(M(r, c)) + (r == 3 && c == 3 ? "]\n" : (c == 3 ? ",\n         " : ", "));
  return s;
}

}  // namespace

namespace {

// `text` as a YAML double-quoted scalar: any comment reads back as written.
std::string Quoted(const std::string& text) {
  std::string q = "\"";
  for (const char ch : text) {
    if (ch == '"' || ch == '\\') q += '\\';
    q += ch == '\n' ? ' ' : ch;
  }
  return q + "\"";
}

}  // namespace

void WriteCameraSensorYaml(const std::string& path, const SensorYamlCamera& c, const std::string& comment,
                           const std::string& extra) {
  std::string d;
  for (std::size_t i = 0; i < c.distortion_coefficients.size(); ++i)
    d += (i ? ", " : "") + Number(c.distortion_coefficients[i]);
  WriteText(path, "%YAML:1.0\nsensor_type: camera\ncomment: " + Quoted(comment) + "\n" + TransformYaml(c.T_BS) +
                      "rate_hz: " + Number(c.rate_hz) + "\nresolution: [" + std::to_string(c.width) + ", " +
                      std::to_string(c.height) + "]\ncamera_model: pinhole\nintrinsics: [" + Number(c.intrinsics[0]) +
                      ", " + Number(c.intrinsics[1]) + ", " + Number(c.intrinsics[2]) + ", " +
                      Number(c.intrinsics[3]) + "]\ndistortion_model: " + c.distortion_model +
                      "\ndistortion_coefficients: [" + d + "]\n" + extra);
}

void WriteCameraSensorYaml(const std::string& path, const CameraCalibration& c, const std::string& comment) {
  const CameraIntrinsics& k = c.intrinsics;
  const std::array<double, 4> d = k.Coefficients();
  const SensorYamlCamera s{c.mount.T_B_C(), c.rate_hz, k.width, k.height, {k.fx, k.fy, k.cx, k.cy},
                           SensorYamlDistortionName(k.distortion), {d.begin(), d.end()}};
  WriteCameraSensorYaml(path, s, comment,
                        "timeshift_cam_imu: " + Number(-c.mount.time_offset_s) + "\nmurk_mount:\n  position_m: [" +
                            Number(c.mount.position_m.x()) + ", " + Number(c.mount.position_m.y()) + ", " +
                            Number(c.mount.position_m.z()) + "]\n  rotation_rpy_rad: [" +
                            Number(c.mount.rotation_rpy_rad.x()) + ", " + Number(c.mount.rotation_rpy_rad.y()) + ", " +
                            Number(c.mount.rotation_rpy_rad.z()) + "]\n");
}

void WriteImuSensorYaml(const std::string& path, const ImuNoiseParams& imu, const std::string& comment) {
  WriteText(path, "%YAML:1.0\nsensor_type: imu\ncomment: " + Quoted(comment) + "\n" + TransformYaml(Eigen::Isometry3d::Identity()) +
                      "rate_hz: " + Number(imu.rate_hz) + "\ngyroscope_noise_density: " +
                      Number(imu.gyro_noise_density_rad_s_rthz) + "\ngyroscope_random_walk: " +
                      Number(imu.gyro_random_walk_rad_s2_rthz) + "\naccelerometer_noise_density: " +
                      Number(imu.accel_noise_density_m_s2_rthz) + "\naccelerometer_random_walk: " +
                      Number(imu.accel_random_walk_m_s3_rthz) + "\n");
}

}  // namespace murk::drivers
