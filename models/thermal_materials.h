// What surfaces are in the thermal band: temperature and emissivity per
// MuJoCo material, with a spatial temperature texture so that no surface is
// perfectly flat.  Read from models/materials/<table>.yaml; a geom whose
// material is not listed gets `default_material`.
#pragma once

#include <string>
#include <vector>

#include "models/params.h"

namespace murk {

struct ThermalMaterial {
  std::string name;               // MuJoCo material name
  double temperature_c{20.0};
  double emissivity{0.9};
  double texture_amplitude_K{0.3};  // standard deviation of the temperature texture
  double texture_scale_m{0.5};      // its spatial scale
  // Fine surface detail (stains, aggregate, wear: temperature and emissivity
  // patches at centimetre scale), 4 octaves below detail_scale_m, each kept
  // only where the pixel resolves it.
  double detail_amplitude_K{0.0};   // standard deviation of the detail
  double detail_scale_m{0.1};       // its coarsest lattice spacing

  template <class V>
  void Visit(V& v) {
    v("name", name);
    v("temperature_c", temperature_c, InRange(-60.0, 400.0));
    v("emissivity", emissivity, InRange(0.01, 1.0));
    v("texture_amplitude_K", texture_amplitude_K, NonNegative());
    v("texture_scale_m", texture_scale_m, Positive());
    v("detail_amplitude_K", detail_amplitude_K, NonNegative());
    v("detail_scale_m", detail_scale_m, Positive());
  }
};

struct ThermalMaterialTable {
  double air_temperature_c{18.0};  // fog and dust
  ThermalMaterial default_material{"default", 18.0, 0.9, 0.3, 0.5};
  std::vector<ThermalMaterial> materials;

  template <class V>
  void Visit(V& v) {
    v("air_temperature_c", air_temperature_c, InRange(-60.0, 100.0));
    v("default_material", default_material);
    v("materials", materials);
  }

  /// The entry for a MuJoCo material name (the default if none).
  const ThermalMaterial& Find(const std::string& material) const {
    for (const auto& m : materials)
      if (m.name == material) return m;
    return default_material;
  }
};

}  // namespace murk
