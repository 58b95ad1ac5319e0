// Pseudo-thermal (LWIR, 8–14 µm) image formation of a FLIR Tau 2-like
// radiometric camera, from a geom-id render and depth.
//
// Per render pixel, with the surface's material (models/thermal_materials.h),
// the emitted radiance L below, resampled bilinearly to the camera's pixels
// (the render rounded to them would put edges up to half a pixel off):
//   T      = T_material + A_texture·n(p_W / scale)
//            + A_detail·n_d(p_W / detail_scale, o(s))           (°C)
//            n_d: 4 octaves, band-limited to o(s) = log2(detail_scale / s) − 1
//            octaves, s the pixel's footprint on the surface (m/px), so that
//            an octave of lattice spacing L is whole while L ≥ 4·s and gone
//            at L = 2·s: detail appears as the camera closes in, never aliases
//            (baked onto the surfaces once: sim/surface_detail.h)
//   L      = ε·B(T) + (1 − ε)·B(T_background)               in-band radiance
//   L      ← G_σ ∗ L, then the bolometer's lag y(t) = ∫(1/τ)e^(−s/τ)·L(t − s) ds
//            (optics_blur_sigma_px, time_constant_s: sim/image_motion.h)
//   L'     = L·t + B(T_air)·(1 − t),  t = exp(−β_lwir·τ/β)   (fog; dust splats)
//   counts = c_ref + (1 + g_ij)·(L' − B(T_ref))·k_c/B'(T_ref) + o_ij + o_col(j)
//            + drift(t) + NETD·k_c·n                           → clamp to 14 bits
// with B(T) = ∫ 2hc²/λ⁵ / (exp(hc/λkT) − 1) dλ over 8–14 µm and k_c the
// responsivity in counts per kelvin at T_ref.  The drift (offset plus a
// shading gradient) random-walks between flat-field corrections; an FFC
// repeats the last frame for ffc_duration_s (flagged `frozen`) and resets it.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <utility>
#include <vector>

#include "models/camera_rig.h"
#include "models/messages.h"
#include "models/thermal_materials.h"
#include "sim/camera_geometry.h"
#include "sim/image_motion.h"
#include "sim/image_noise.h"
#include "sim/procedural_noise.h"
#include "sim/surface_detail.h"
#include "sim/visible_camera.h"

namespace murk::sim {

/// In-band (8–14 µm) blackbody radiance B(T) in W/(m²·sr), T in °C.
double BandRadiance(double temperature_c);

class ThermalCamera {
 public:
  /// `geom_materials[g]`: the thermal material of model geom g;
  /// `geom_surfaces[g]`: its surface, for baking its detail (missing or
  /// kOther: the detail is evaluated per pixel).
  ThermalCamera(const ThermalCameraParams& params, double air_temperature_c,
                std::vector<ThermalMaterial> geom_materials, std::vector<GeomSurface> geom_surfaces,
                std::uint64_t seed);

  const CameraGeometry& geometry() const { return geometry_; }
  const ThermalCameraParams& params() const { return params_; }

  CameraFrame Form(const cv::Mat& render_geom_ids, const cv::Mat& render_depth_m,
                   const ImagingConditions& conditions, std::int64_t t_ns);

  /// Starts a flat-field correction now (a scenario event).
  void ForceFfc(std::int64_t t_ns);
  /// True while the output is frozen by an FFC.
  bool InFfc(std::int64_t t_ns) const { return t_ns < ffc_end_ns_; }
  /// True when Form() at t_ns repeats the last frame and needs no render.
  bool Frozen(std::int64_t t_ns) const { return InFfc(t_ns) && !last_.image.data.empty(); }

 private:
  // Form's stages, in order.
  /// The last frame again, stamped t_ns (an FFC freezes the output).
  CameraFrame FrozenFrame(std::int64_t t_ns) const;
  /// The drift's random walk of offset and shading up to t_ns.
  void StepDrift(std::int64_t t_ns);
  /// n_t of the formula above on the render's pixels: value noise at a
  /// coarse grid of world points, band-limited to the grid, upsampled.
  cv::Mat SurfaceTexture(const cv::Mat& ids, const cv::Mat& depth_m, const Eigen::Isometry3d& T_W_C);
  /// L = ε·L(T) + (1 − ε)·L_bg per render pixel, T with texture and detail.
  cv::Mat EmittedRadiance(const cv::Mat& ids, const cv::Mat& texture, const cv::Mat& detail) const;
  /// The optics' blur, the bolometer's lag and the fog on L (camera
  /// pixels); the fog's transmission (empty without fog).
  cv::Mat ThroughOpticsAndFog(const cv::Mat& depth_m, const ImagingConditions& c, cv::Mat& L);
  /// The dust grains at air temperature into L, the pixels they touch into
  /// dust_touches_.
  void SplatThermalDust(const cv::Mat& depth_m, const ImagingConditions& c, const cv::Mat& transmission, cv::Mat& L);
  /// L (and the dust-free L_clean, if not empty) as 14-bit counts into
  /// `frame`, and the dust label.
  void Output(const cv::Mat& L, const cv::Mat& L_clean, bool dust_on, std::int64_t t_ns, CameraFrame& frame);

  double Counts(double radiance) const;
  /// (a, b): counts = a·L + b, the linear response at the reference
  /// temperature, before the fixed-pattern noise, the drift and the noise.
  std::pair<float, float> CountsLine() const;
  /// Radiance L on the camera's pixels → 14-bit counts in `counts`, with
  /// the fixed-pattern noise, the drift and the temporal noise `noise`.
  void Expose(const cv::Mat& L, NoiseTable::Stream noise, std::uint16_t* counts) const;
  /// n_d of the formula above per pixel of `ids` (0 off detailed surfaces),
  /// unit σ; `normalized` holds those pixels' rays (x_n, y_n).  Empty when
  /// no material has detail.
  cv::Mat Detail(const cv::Mat& ids, const cv::Mat& depth_m, const cv::Mat& normalized,
                 const Eigen::Isometry3d& T_W_C);

  ThermalCameraParams params_;
  double air_temperature_c_;
  std::vector<ThermalMaterial> geom_materials_;
  CameraGeometry geometry_;
  NoiseTable noise_;
  Bolometer bolometer_;
  ValueNoise3 texture_;
  SurfaceDetail detail_;
  std::mt19937_64 rng_;
  cv::Mat fpn_gain_, fpn_offset_;  // CV_32F, fixed for the run
  double drift_offset_{0.0};
  Eigen::Vector2d drift_gradient_{Eigen::Vector2d::Zero()};  // counts per image width/height
  std::int64_t last_t_ns_{-1};
  std::int64_t next_ffc_ns_;
  std::int64_t ffc_end_ns_{-1};
  bool drift_reset_pending_{false};
  CameraFrame last_;  // repeated while an FFC freezes the output
  DustTouches dust_touches_;  // the pixels this frame's grains covered
};

}  // namespace murk::sim
