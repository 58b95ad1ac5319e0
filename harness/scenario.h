// A scenario: everything one run needs, read from a YAML file plus
// command-line overrides, validated before anything runs.
#pragma once

#include <array>
#include <optional>

#include <cstdint>
#include <string>
#include <vector>

#include "controller/attitude_controller.h"
#include "estimator/ekf.h"
#include "estimator/estimator_params.h"
#include "controller/linear_mpc.h"
#include "controller/min_snap_trajectory.h"
#include "models/occupancy_grid.h"
#include "controller/path_planner.h"
#include "controller/position_pid.h"
#include "controller/safety_monitor.h"
#include "controller/waypoint_trajectory.h"
#include "models/config.h"
#include "models/camera_calibration.h"
#include "models/camera_rig.h"
#include "models/imu_spec.h"
#include "models/thermal_materials.h"
#include "models/vehicle_spec.h"
#include "sim/camera_system.h"
#include "sim/obscurants.h"
#include "sim/world.h"

namespace murk {

/// The filter's calibration of a camera from a file: a sensor.yaml in the
/// EuRoC/Kalibr convention (drivers/kalibr_yaml.h: intrinsics, radial-
/// tangential distortion, T_BS, timeshift_cam_imu), e.g. what
/// `murk calibrate imu` writes.  A camera named here is believed as its file
/// says, in place of the true rig with calibration_error (which then does
/// not apply to it); its rate and whether it is on stay the scenario's.
struct CalibrationFilesParams {
  FilePath visible;
  FilePath thermal;

  template <class V>
  void Visit(V& v) {
    v("visible", visible);
    v("thermal", thermal);
  }
};

struct SensorsParams {
  ImuNoiseParams imu;
  ImuVibrationParams imu_vibration;  // what the frame carries to the IMU mount from the rotors
  ImuHardwareParams imu_hardware;    // the sensor's filter and errors beyond its noise
  FilePath rig;  // camera rig file; empty: no cameras
  VisibleCameraParams visible;  // defaults from the rig; keys here override it
  ThermalCameraParams thermal;
  // What the filter believes differs from the above (the truth the simulator
  // uses): by these errors, or as calibration files say.
  CalibrationErrorParams calibration_error;
  CalibrationFilesParams calibration;

  template <class V>
  void Visit(V& v) {
    v("imu", imu);
    v("imu_vibration", imu_vibration);
    v("imu_hardware", imu_hardware);
    v("rig", rig);
    v("visible", visible);
    v("thermal", thermal);
    v("calibration_error", calibration_error);
    v("calibration", calibration);
  }
};

/// Something that happens at a given time: lights switched by name prefix
/// (a light group), a forced thermal flat-field correction, or a camera
/// that stops delivering frames (a dropout: cable, driver) and comes back.
struct EventParams {
  double time_s{0.0};
  std::string lights_off;
  std::string lights_on;
  bool ffc{false};
  std::string camera_off;  // "visible" or "thermal"
  std::string camera_on;

  template <class V>
  void Visit(V& v) {
    v("time_s", time_s, NonNegative());
    v("lights_off", lights_off);
    v("lights_on", lights_on);
    v("ffc", ffc);
    v("camera_off", camera_off, OneOf({"", "visible", "thermal"}));
    v("camera_on", camera_on, OneOf({"", "visible", "thermal"}));
  }
};

struct OutputParams {
  double frames_every_s{0.0};  // 0: no sample frames
  bool video{true};            // video.mp4: visible | thermal with the masks and the estimate's error
  double video_rate_hz{10.0};  // frames per second of video.mp4 (at most the visible camera's rate)
  double video_scale{0.75};    // its size against the cameras' images
  // dataset/: the sensors as delivered, for murk replay and other
  // estimators: "" none, "euroc" an EuRoC ASL folder, "bag" a ROS1 bag
  // (drivers/recording.h); with the filter's settings as estimator.yaml.
  std::string record;

  template <class V>
  void Visit(V& v) {
    v("frames_every_s", frames_every_s, NonNegative());
    v("video", video);
    v("video_rate_hz", video_rate_hz, InRange(1.0, 120.0));
    v("video_scale", video_scale, InRange(0.25, 1.0));
    v("record", record, OneOf({"", "euroc", "bag"}));
  }
};

/// What the position controller flies on: the simulator's state, or the
/// filter's estimate (closed loop).
enum class StateSource { kGroundTruth, kEstimate };
template <>
struct EnumNames<StateSource> {
  static constexpr std::pair<StateSource, const char*> kNames[] = {{StateSource::kGroundTruth, "groundtruth"},
                                                                   {StateSource::kEstimate, "estimate"}};
};

/// The position controller: the linear MPC or the PID.
enum class ControllerKind { kMpc, kPid };
template <>
struct EnumNames<ControllerKind> {
  static constexpr std::pair<ControllerKind, const char*> kNames[] = {{ControllerKind::kMpc, "mpc"},
                                                                      {ControllerKind::kPid, "pid"}};
};

struct ControlParams {
  StateSource state_source{StateSource::kGroundTruth};
  ControllerKind controller{ControllerKind::kMpc};
  double rate_hz{100.0};  // position controller
  controller::AttitudeControlParams attitude;
  controller::PositionPidParams pid;
  controller::LinearMpcParams mpc;
  controller::SafetyParams safety;  // closed loop: the filter's health

  template <class V>
  void Visit(V& v) {
    v("state_source", state_source);
    v("controller", controller);
    v("rate_hz", rate_hz, Positive());
    v("attitude", attitude);
    v("pid", pid);
    v("mpc", mpc);
    v("safety", safety);
  }
};

/// How a goal mission is planned (mission.type: goal).
struct PlanningParams {
  OccupancyGridParams grid;
  controller::PathPlannerParams planner;
  controller::MinSnapParams trajectory;

  template <class V>
  void Visit(V& v) {
    v("grid", grid);
    v("planner", planner);
    v("trajectory", trajectory);
  }
};

struct ScenarioParams {
  std::string name;            // default: the file's stem
  std::uint64_t seed{1};       // every random source derives from it
  double duration_s{0.0};      // 0: the mission's duration + settle_s
  double settle_s{3.0};
  sim::WorldParams world;
  SensorsParams sensors;
  ControlParams control;
  controller::MissionParams mission;
  sim::RenderParams render;
  sim::ObscurantParams obscurants;
  std::vector<EventParams> events;
  estimator::EstimatorParams estimator;
  OutputParams output;
  PlanningParams planning;

  template <class V>
  void Visit(V& v) {
    v("name", name);
    v("seed", seed);
    v("duration_s", duration_s, InRange(0.0, 86400.0));
    v("settle_s", settle_s, NonNegative());
    v("world", world);
    v("sensors", sensors);
    v("control", control);
    v("mission", mission);
    v("planning", planning);
    v("render", render);
    v("obscurants", obscurants);
    v("events", events);
    v("estimator", estimator);
    v("output", output);
  }

  /// True when the scenario has at least one camera.
  bool HasCameras() const {
    return !sensors.rig.path.empty() && (sensors.visible.enabled || sensors.thermal.enabled);
  }
};

/// A validated scenario with the vehicle spec and material table it names.
struct Scenario {
  ScenarioParams params;
  VehicleSpec vehicle;
  ThermalMaterialTable materials;
  std::string file;

  CameraRig rig() const { return {params.sensors.visible, params.sensors.thermal}; }
  /// The calibration the filter reads: the true rig with
  /// sensors.calibration_error, or sensors.calibration's files.
  RigCalibration BelievedRig() const;
  /// sensors.calibration's files as read (visible, thermal; empty: none).
  std::array<std::optional<CameraCalibration>, 2> calibration_files;
  /// The IMU noise the filter reads: the true one × calibration_error.imu_noise_scale.
  ImuNoiseParams BelievedImu() const;
};

/// Reads `file`, applies `overrides` ("a.b.c=value", in order), validates.
/// Throws ConfigError with file, line and key.
Scenario LoadScenario(const std::string& file, const std::vector<std::string>& overrides);

/// The effective configuration as YAML text (what config.yaml holds).
std::string EffectiveConfigYaml(ScenarioParams params);

}  // namespace murk
