// Fog and dust, applied to the images from the depth buffer.
//
// Fog (Koschmieder): a surface at range d seen through fog keeps the
// fraction t = exp(−τ) of its radiance and gains airlight:
//   I = J·t + A·(1 − t),   τ = β·d·(1 + a·n̄),   β_vis = 3.912 / V,  β_lwir = k·β_vis
// where n̄ is the mean of a slowly drifting 3-D density texture (value noise,
// amplitude a) at three points along the ray.  In the visible band A is the
// light the fog scatters toward the camera, taken as the frame's mean
// intensity (the illumination around the camera) times `airlight_gain`; in
// the thermal band A is the radiance of air at its temperature.
//
// Dust: puffs of grains stirred by the rotors (brownout).  A hovering
// rotor's wake does not lift sediment steadily: the tip vortices that reach
// the ground with the wall jet mobilise and uplift it in bursts, each a
// small cloud that rises in the ground vortex, is carried by the large
// eddies of the stirred air and spreads by the small ones (Johnson, Leishman
// & Sydney 2010; Sydney, Baharani & Leishman 2011).  So puffs start at a
// Poisson rate that grows with thrust and with proximity to the ground,
// each at a random point under the vehicle; a puff's centre moves with an
// Ornstein–Uhlenbeck (Langevin) eddy velocity, each grain adds its own
// relative one (Taylor dispersion: the puff grows as √(2·u'²·T·t) once
// t ≫ T), grains settle at their terminal speed and leave the air on the
// ground.  The speckle-sized grains (tens of µm and more) settle within
// seconds, so there is no long-lived uniform population: a given line of
// sight holds dust intermittently.  The cameras splat the grains into the
// image (sim/visible_camera, sim/thermal_camera).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "models/params.h"
#include "sim/procedural_noise.h"

namespace murk::sim {

struct FogParams {
  bool enabled{false};
  double visibility_m{10.0};       // meteorological visibility V (visible band)
  double lwir_ratio{0.02};         // k = β_lwir / β_vis
  double density_variation{0.5};   // a
  double density_scale_m{4.0};     // size of the density texture
  Eigen::Vector3d drift_m_s{0.05, 0.02, 0.01};
  double airlight_gain{0.8};

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled);
    v("visibility_m", visibility_m, InRange(0.1, 1e5));
    v("lwir_ratio", lwir_ratio, InRange(0.0, 1.0));
    v("density_variation", density_variation, InRange(0.0, 1.0));
    v("density_scale_m", density_scale_m, Positive());
    v("drift_m_s", drift_m_s);
    v("airlight_gain", airlight_gain, InRange(0.0, 10.0));
  }

  double beta_visible_1_m() const { return 3.912 / visibility_m; }
};

struct DustParams {
  bool enabled{false};
  int max_particles{40000};
  double puff_rate_per_s{8.0};       // bursts at hover thrust on the ground (Poisson)
  int particles_per_puff{1500};      // coarse grains per burst (≈ 2 mg of 100 µm grit)
  double puff_radius_m{0.15};        // initial size (σ per axis): a ground-vortex core
  double downwash_height_m{2.5};     // no lifting above this height
  double lift_radius_m{1.5};         // puffs rise within this radius of the vehicle
  double lift_speed_m_s{2.0};        // initial speed of a puff, outward and up (ground-vortex upwash)
  double eddy_speed_m_s{0.5};        // rms velocity of the large eddies that carry a puff
  double dispersion_speed_m_s{0.3};  // rms velocity of a grain relative to its puff
  double eddy_time_s{0.5};           // Lagrangian time scale T of both velocities
  double settling_speed_m_s{0.5};    // terminal speed of a 100 µm rock grain
  double lifetime_s{6.0};            // a bound on a grain's age (settling usually ends it first)
  double particle_radius_m{1e-4};    // a coarse grain: only these show as speckles
  double albedo{0.8};
  double thermal_contrast{0.003};    // fraction of a particle's contrast seen in LWIR (particles ≪ 10 µm wavelength)

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled);
    v("max_particles", max_particles, InRange(0, 200000));
    v("puff_rate_per_s", puff_rate_per_s, NonNegative());
    v("particles_per_puff", particles_per_puff, InRange(1, 100000));
    v("puff_radius_m", puff_radius_m, Positive());
    v("downwash_height_m", downwash_height_m, NonNegative());
    v("lift_radius_m", lift_radius_m, Positive());
    v("lift_speed_m_s", lift_speed_m_s, NonNegative());
    v("eddy_speed_m_s", eddy_speed_m_s, NonNegative());
    v("dispersion_speed_m_s", dispersion_speed_m_s, NonNegative());
    v("eddy_time_s", eddy_time_s, Positive());
    v("settling_speed_m_s", settling_speed_m_s, NonNegative());
    v("lifetime_s", lifetime_s, Positive());
    v("particle_radius_m", particle_radius_m, InRange(1e-5, 0.05));
    v("albedo", albedo, InRange(0.0, 1.0));
    v("thermal_contrast", thermal_contrast, InRange(0.0, 1.0));
  }
};

struct ObscurantParams {
  FogParams fog;
  DustParams dust;

  template <class V>
  void Visit(V& v) {
    v("fog", fog);
    v("dust", dust);
  }
};

/// The fog's spatially varying optical depth.
class FogField {
 public:
  FogField(const FogParams& params, std::uint64_t seed) : params_(params), noise_(seed) {}

  /// Relative density 1 + a·n at p_W at time t (≥ 0).
  double RelativeDensity(const Eigen::Vector3d& p_W, double t_s) const;
  /// τ/β along the ray from `origin_W` of length `range_m` in direction `dir_W`.
  double OpticalLength(const Eigen::Vector3d& origin_W, const Eigen::Vector3d& dir_W,
                       double range_m, double t_s) const;
  const FogParams& params() const { return params_; }

 private:
  FogParams params_;
  ValueNoise3 noise_;
};

struct DustParticle {
  Eigen::Vector3d p_W;
  Eigen::Vector3d v_W;  // relative to its puff
  double age_s;
  int puff;             // index into DustCloud::puffs()
};

/// A burst of dust: the velocity of the eddy that carries its grains.
struct DustPuff {
  Eigen::Vector3d v_W;
  int id;  // unique over the run, in order of birth
};

class DustCloud {
 public:
  DustCloud(const DustParams& params, std::uint64_t seed) : params_(params), rng_(seed) {}

  /// Advances by dt_s with the vehicle at p_vehicle_W producing the fraction
  /// `thrust_ratio` of its hover thrust, above ground at `ground_z_m`.
  void Step(double dt_s, const Eigen::Vector3d& p_vehicle_W, double thrust_ratio, double ground_z_m);

  const std::vector<DustParticle>& particles() const { return particles_; }
  const std::vector<DustPuff>& puffs() const { return puffs_; }
  const DustParams& params() const { return params_; }
  /// Puffs started since construction.
  int puffs_started() const { return next_id_; }

 private:
  void StartPuff(const Eigen::Vector3d& p_vehicle_W, double ground_z_m);
  Eigen::Vector3d Normal3() { return {normal_(rng_), normal_(rng_), normal_(rng_)}; }
  DustParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::vector<DustParticle> particles_;
  std::vector<DustPuff> puffs_;
  int next_id_{0};
};

}  // namespace murk::sim
