#include "harness/scenario.h"

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>

#include "drivers/kalibr_yaml.h"
#include "sim/camera_geometry.h"

namespace murk {
namespace {

// Each sensor and loop must tick on the physics clock exactly.
void RequireDivides(const ConfigDocument& doc, double physics_hz, double rate_hz,
                    const std::string& key) {
  const double ratio = physics_hz / rate_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0)
    throw ConfigError(Locate(doc, key) + ": " + FormatDouble(rate_hz) +
                      " Hz must divide world.physics_rate_hz (" + FormatDouble(physics_hz) + " Hz)");
}

// The document has the map entry section.key.
bool HasKey(const ConfigDocument& doc, const char* section, const char* key) {
  const YAML::Node& root = doc.root;
  if (!root || !root.IsMap()) return false;
  const YAML::Node sub = root[section];
  return sub && sub.IsMap() && sub[key];
}

// The document's parameters: the rig file's cameras first, the scenario's
// own sensors.visible / sensors.thermal keys over them (a second read).
void ReadParams(const ConfigDocument& doc, ScenarioParams& params) {
  ConfigReader::Read(doc, params);
  if (!params.sensors.rig.path.empty()) {
    CameraRig rig;
    ConfigReader::Read(LoadConfigDocument(params.sensors.rig.path), rig);
    params.sensors.visible = rig.visible;
    params.sensors.thermal = rig.thermal;
    ConfigReader::Read(doc, params);
  }
}

// The required files, the loop rates, the mission and the planning grid.
void CheckBasics(const ConfigDocument& doc, const ScenarioParams& p) {
  if (p.world.environment.path.empty())
    throw ConfigError(Locate(doc, "world.environment") + ": missing (an MJCF file)");
  if (p.world.vehicle.path.empty())
    throw ConfigError(Locate(doc, "world.vehicle") + ": missing (a vehicle spec file)");
  const double physics = p.world.physics_rate_hz;
  RequireDivides(doc, physics, p.sensors.imu.rate_hz, "sensors.imu.rate_hz");
  RequireDivides(doc, physics, p.control.rate_hz, "control.rate_hz");
  RequireDivides(doc, physics, p.control.attitude.rate_hz, "control.attitude.rate_hz");
  if (p.mission.type == controller::MissionType::kGoal && !HasKey(doc, "mission", "goal"))
    throw ConfigError(Locate(doc, "mission.type") + ": 'goal' needs mission.goal.position_m");
  if (p.mission.type == controller::MissionType::kWaypoints && p.mission.waypoints.empty() &&
      HasKey(doc, "mission", "goal"))
    throw ConfigError(Locate(doc, "mission.goal") +
                      ": a goal is given but mission.type is 'waypoints' (set mission.type: goal)");
  const auto& grid = p.planning.grid;
  for (int i = 0; i < 3; ++i)
    if (grid.bounds_max_m[i] <= grid.bounds_min_m[i])
      throw ConfigError(Locate(doc, "planning.grid.bounds_max_m") +
                        ": must exceed planning.grid.bounds_min_m on every axis");
}

// Cameras whose lens model cannot be inverted.
void CheckCameras(const ConfigDocument& doc, const ScenarioParams& p) {
  if (!p.HasCameras()) return;
  const std::pair<const char*, const CameraIntrinsics*> cams[] = {
      {"sensors.visible.intrinsics", &p.sensors.visible.intrinsics},
      {"sensors.thermal.intrinsics", &p.sensors.thermal.intrinsics}};
  for (const auto& [key, intrinsics] : cams) {
    try {
      sim::CameraGeometry geometry(*intrinsics);
    } catch (const ConfigError& e) {
      throw ConfigError(Locate(doc, key) + ": " + e.what());
    }
  }
}

// Calibration files: read now, their images the size of the true camera's.
void ReadCalibrationFiles(const ConfigDocument& doc, Scenario& s) {
  const ScenarioParams& p = s.params;
  const std::pair<const FilePath*, const CameraCalibration*> files[] = {
      {&p.sensors.calibration.visible, &p.sensors.visible}, {&p.sensors.calibration.thermal, &p.sensors.thermal}};
  for (std::size_t c = 0; c < 2; ++c) {
    if (files[c].first->path.empty()) continue;
    const std::string key = std::string("sensors.calibration.") + (c == 0 ? "visible" : "thermal");
    const CameraCalibration calibration = drivers::ReadCameraSensorYaml(files[c].first->path);
    const CameraIntrinsics &k = calibration.intrinsics, &truth = files[c].second->intrinsics;
    if (k.width != truth.width || k.height != truth.height)
      throw ConfigError(Locate(doc, key) + ": " + files[c].first->path + " is for " + std::to_string(k.width) + "x" +
                        std::to_string(k.height) + " images, the camera's are " + std::to_string(truth.width) + "x" +
                        std::to_string(truth.height));
    s.calibration_files[c] = calibration;
  }
}

// The estimator's settings against each other and the flight's.
void CheckEstimator(const ConfigDocument& doc, const ScenarioParams& p) {
  for (const char* cam : {"visible", "thermal"}) {
    const auto& m = std::string(cam) == "visible" ? p.estimator.entropy_mask.visible
                                                  : p.estimator.entropy_mask.thermal;
    const std::string key = std::string("estimator.entropy_mask.") + cam + ".min_candidate_frames";
    if (m.min_candidate_frames > m.window_frames)
      throw ConfigError(Locate(doc, key) + ": " + std::to_string(m.min_candidate_frames) +
                        " frames of a window of " + std::to_string(m.window_frames) + " can never be reached");
  }
  const bool filter = p.HasCameras() && p.estimator.ekf.enabled;
  const double physics = p.world.physics_rate_hz;
  if (p.control.state_source == StateSource::kEstimate && !filter)
    throw ConfigError(Locate(doc, "control.state_source") +
                      ": 'estimate' needs the filter (a camera and estimator.ekf.enabled: true)");
  if (filter && p.mission.ground_idle_s < p.estimator.ekf.init_duration_s)
    throw ConfigError(Locate(doc, "mission.ground_idle_s") + ": " + FormatDouble(p.mission.ground_idle_s) +
                      " s is shorter than estimator.ekf.init_duration_s (" +
                      FormatDouble(p.estimator.ekf.init_duration_s) +
                      " s): the filter initialises while the vehicle rests on the ground");
  if (p.control.state_source == StateSource::kEstimate && p.estimator.latency_s * physics < 1.0 - 1e-9)
    throw ConfigError(Locate(doc, "estimator.latency_s") + ": " + FormatDouble(p.estimator.latency_s) +
                      " s is shorter than one physics step (1/world.physics_rate_hz)");
  const std::pair<const char*, std::pair<int, int>> level_ranges[] = {
      {"estimator.corners", {p.estimator.corners.first_level, p.estimator.corners.last_level}},
      {"estimator.ekf.patch", {p.estimator.ekf.patch.first_level, p.estimator.ekf.patch.last_level}}};
  for (const auto& [key, levels] : level_ranges)
    if (levels.first > levels.second)
      throw ConfigError(Locate(doc, std::string(key) + ".last_level") + ": level " + std::to_string(levels.second) +
                        " is below first_level " + std::to_string(levels.first));
}

// Load the world once: a model that does not load, or an event naming a
// light group that does not exist, is an input error found before the run.
void CheckWorld(const ConfigDocument& doc, const Scenario& s) {
  const ScenarioParams& p = s.params;
  sim::World world(p.world, s.vehicle);
  if (p.HasCameras() && world.SetLights(p.render.led_light, true) == 0)
    throw ConfigError(Locate(doc, "render.led_light") + ": no light named '" + p.render.led_light +
                      "' in the world or the vehicle");
  if (p.events.size() > 64) throw ConfigError(Locate(doc, "events") + ": at most 64 events");
  for (std::size_t i = 0; i < p.events.size(); ++i) {
    const EventParams& e = p.events[i];
    const std::string key = "events[" + std::to_string(i) + "]";
    if (e.lights_off.empty() && e.lights_on.empty() && !e.ffc && e.camera_off.empty() && e.camera_on.empty())
      throw ConfigError(Locate(doc, "events") + ": " + key +
                        " does nothing (lights_off, lights_on, ffc, camera_off or camera_on)");
    for (const std::string* group : {&e.lights_off, &e.lights_on})
      if (!group->empty() && world.SetLights(*group, true) == 0)
        throw ConfigError(Locate(doc, "events") + ": " + key + ": no light named '" + *group +
                          "...' in " + p.world.environment.path + " or the vehicle");
  }
}

}  // namespace

Scenario LoadScenario(const std::string& file, const std::vector<std::string>& overrides) {
  ConfigDocument doc = LoadConfigDocument(file);
  ApplyOverrides(doc, overrides);
  Scenario s;
  s.file = file;
  ReadParams(doc, s.params);
  if (s.params.name.empty()) s.params.name = std::filesystem::path(file).stem().string();
  CheckBasics(doc, s.params);
  s.vehicle = LoadVehicleSpec(s.params.world.vehicle.path);
  if (!s.params.world.thermal_materials.path.empty())
    ConfigReader::Read(LoadConfigDocument(s.params.world.thermal_materials.path), s.materials);
  CheckCameras(doc, s.params);
  ReadCalibrationFiles(doc, s);
  CheckEstimator(doc, s.params);
  CheckWorld(doc, s);
  return s;
}

RigCalibration Scenario::BelievedRig() const {
  const SensorsParams& s = params.sensors;
  RigCalibration rig{BelievedCalibration(s.visible, s.calibration_error.visible),
                     BelievedCalibration(s.thermal, s.calibration_error.thermal)};
  CameraCalibration* believed[] = {&rig.visible, &rig.thermal};
  for (std::size_t c = 0; c < 2; ++c) {
    if (!calibration_files[c]) continue;
    const bool enabled = believed[c]->enabled;
    const double rate_hz = believed[c]->rate_hz;
    *believed[c] = *calibration_files[c];
    believed[c]->enabled = enabled;
    believed[c]->rate_hz = rate_hz;
  }
  return rig;
}

ImuNoiseParams Scenario::BelievedImu() const {
  ImuNoiseParams imu = params.sensors.imu;
  const double k = params.sensors.calibration_error.imu_noise_scale;
  imu.gyro_noise_density_rad_s_rthz *= k;
  imu.gyro_random_walk_rad_s2_rthz *= k;
  imu.accel_noise_density_m_s2_rthz *= k;
  imu.accel_random_walk_m_s3_rthz *= k;
  return imu;
}

std::string EffectiveConfigYaml(ScenarioParams params) {
  return ToYamlText(ConfigWriter::Write(params));
}

}  // namespace murk
