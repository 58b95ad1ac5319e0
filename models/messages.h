// The messages every part of murk exchanges: the simulator and the hardware
// drivers produce them, the estimator and the controller consume them.
// Time is int64 nanoseconds (`t_ns`) on the IMU clock; frames follow
// docs/notation.md (W world z-up, B body/IMU).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace murk {

/// Gravity magnitude; W has z up, so g_W = (0, 0, −kGravity_m_s2).  The
/// simulator's MuJoCo option uses the same value.
constexpr double kGravity_m_s2 = 9.81;

/// One IMU sample: angular rate and specific force (proper acceleration,
/// f = R_W_B^T (a_W - g_W), so +9.81 m/s² up at rest), both in B.
struct ImuSample {
  std::int64_t t_ns{0};
  Eigen::Vector3d omega_B{Eigen::Vector3d::Zero()};  // rad/s
  Eigen::Vector3d f_B{Eigen::Vector3d::Zero()};      // m/s²
};

/// The vehicle's kinematic state: ground truth in simulation, an estimate on
/// hardware.  `v_W` is the velocity of B in W; `omega_B` the body rate in B.
struct VehicleState {
  std::int64_t t_ns{0};
  Eigen::Vector3d p_W_B{Eigen::Vector3d::Zero()};                 // m
  Eigen::Quaterniond q_W_B{Eigen::Quaterniond::Identity()};      // Hamilton, B→W
  Eigen::Vector3d v_W{Eigen::Vector3d::Zero()};                   // m/s
  Eigen::Vector3d omega_B{Eigen::Vector3d::Zero()};               // rad/s
};

/// The estimator's output at a time: the vehicle's state as VehicleState
/// names it (B in W), with the 6×6 covariance of the pose error (δp, δθ;
/// δθ the world-frame attitude error, R = Exp(δθ)·R̂) and the 3×3 of δv.
/// `omega_B` is the bias-corrected body rate.
struct Odometry {
  std::int64_t t_ns{0};
  Eigen::Vector3d p_W_B{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond q_W_B{Eigen::Quaterniond::Identity()};
  Eigen::Vector3d v_W{Eigen::Vector3d::Zero()};
  Eigen::Vector3d omega_B{Eigen::Vector3d::Zero()};
  Eigen::Matrix<double, 6, 6> pose_covariance{Eigen::Matrix<double, 6, 6>::Zero()};
  Eigen::Matrix3d velocity_covariance{Eigen::Matrix3d::Zero()};

  /// The kinematic part, for a controller.
  VehicleState State() const { return {t_ns, p_W_B, q_W_B, v_W, omega_B}; }
};

/// The filter at an IMU sample: its odometry (at IMU rate) and what a safety
/// monitor watches.
struct EstimateSnapshot {
  bool initialized{false};
  Odometry odometry;
  int tracked_landmarks{0};      // updated by the latest frame of each camera
  double position_sigma_m{0.0};  // √ of the largest position variance
  int resets{0};                 // divergence resets so far
};

/// The DJI Matrice 100 autopilot's command interface (SDK mode 14): roll and
/// pitch angles (ZYX Euler, rad), yaw rate about W's z (rad/s) and collective
/// thrust (N).
struct AttitudeThrustCommand {
  std::int64_t t_ns{0};
  double roll_rad{0.0};
  double pitch_rad{0.0};
  double yaw_rate_rad_s{0.0};
  double thrust_N{0.0};
};

/// The rig's cameras.  The value is the camera's index in every per-camera
/// array (the filter's state, its reports, the metrics).
enum class CameraId : std::uint8_t { kVisible = 0, kThermal = 1 };
constexpr int kCameraCount = 2;
constexpr std::array<CameraId, kCameraCount> kCameraIds = {CameraId::kVisible, CameraId::kThermal};

inline constexpr int IndexOf(CameraId c) { return static_cast<int>(c); }
/// "visible" or "thermal": the camera's name in files, keys and logs.
inline const char* NameOf(CameraId c) { return c == CameraId::kThermal ? "thermal" : "visible"; }
/// The camera named `name`, which must be "visible" or "thermal" (config
/// validation checks names before they get here).
inline CameraId CameraIdOf(const std::string& name) {
  return name == "thermal" ? CameraId::kThermal : CameraId::kVisible;
}

/// A camera image.  Visible images are 8-bit (kMono8); thermal images keep
/// their raw 14-bit counts in 16-bit pixels (kMono16).  `frozen` marks a
/// frame repeated while the camera is busy (a thermal flat-field correction).
struct Image {
  enum class Format { kMono8, kMono16 };
  std::int64_t t_ns{0};
  CameraId camera{CameraId::kVisible};
  Format format{Format::kMono8};
  int width{0};
  int height{0};
  int bit_depth{8};
  std::vector<std::uint8_t> data;  // row-major, width·height·(1 or 2) bytes
  bool frozen{false};
};

/// What a sensor delivers: an IMU sample or a camera image.
using SensorMessage = std::variant<ImuSample, Image>;

/// The stamp of a message.
inline std::int64_t StampOf(const SensorMessage& m) {
  return std::visit([](const auto& x) { return x.t_ns; }, m);
}

/// Thrust commands for the four rotors (N), in the order of VehicleSpec's rotors.
using RotorThrusts = std::array<double, 4>;

/// Seconds ↔ nanoseconds on the IMU clock.
inline double ToSeconds(std::int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }
inline std::int64_t ToNanoseconds(double t_s) {
  return static_cast<std::int64_t>(t_s * 1e9 + (t_s >= 0 ? 0.5 : -0.5));
}

}  // namespace murk
