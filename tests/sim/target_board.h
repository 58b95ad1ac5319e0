// The target-board test world (tests/data/target_board.xml: a board at
// x = 0 facing −x, its left half white and hot, its right half black and
// cold) and a noise-free thermal camera for it, shared by the sim tests.
#pragma once

#include <string>
#include <vector>

#include "models/camera_rig.h"
#include "models/thermal_materials.h"
#include "models/vehicle_spec.h"
#include "sim/world.h"

namespace murk::sim::testing {

inline World TargetBoardWorld() {
  const std::string root = MURK_SOURCE_DIR;
  WorldParams p;
  p.environment.path = root + "/tests/data/target_board.xml";
  p.vehicle.path = root + "/models/vehicles/m100.yaml";
  p.start_position_m = Eigen::Vector3d(-30, 0, 0);
  return World(p, LoadVehicleSpec(p.vehicle.path));
}

/// No temporal or fixed-pattern noise, no drift, no flat-field corrections.
inline ThermalCameraParams NoiselessThermal(const CameraIntrinsics& intrinsics) {
  ThermalCameraParams p;
  p.intrinsics = intrinsics;
  p.netd_K = 0;
  p.fpn_gain_sigma = p.fpn_offset_sigma_counts = p.fpn_column_sigma_counts = 0;
  p.drift_counts_per_rt_s = 0;
  p.ffc_period_s = 0;
  return p;
}

/// Per geom of `world`: the hot half at 40 °C, the cold half at 20 °C.
inline std::vector<ThermalMaterial> BoardMaterials(const World& world) {
  ThermalMaterialTable table;
  table.materials = {{"white_hot", 40.0, 0.95, 0.0, 1.0}, {"black_cold", 20.0, 0.95, 0.0, 1.0}};
  std::vector<ThermalMaterial> per_geom;
  for (int g = 0; g < world.geom_count(); ++g) per_geom.push_back(table.Find(world.GeomMaterial(g)));
  return per_geom;
}

}  // namespace murk::sim::testing
