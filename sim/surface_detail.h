// The thermal camera's fine surface detail n_d (sim/thermal_camera.h),
// baked onto the surfaces it lies on instead of evaluated per pixel.
//
// n_d at a surface point p is 3-D value noise at p / scale, band-limited to o
// octaves (ValueNoise3).  Octave j weighs clamp(o − j, 0, 1), so with
// S_k(p) = n(p, k) the whole-octave sums,
//   n(p, o) = S_ℓ(p) + f·(S_ℓ+1(p) − S_ℓ(p)),   ℓ = ⌊o⌋, f = o − ℓ, S_0 = 0,
// exactly: a mip pyramid whose level k is S_k.
//
// Every plane, box face, cylinder side and cylinder cap of a geom fixed to
// the world is a chart: a map (a, b) ↦ p_W from surface parameters in metres
// of arc length (a box face: its two in-plane local coordinates; a cylinder
// side: (r·φ, z)).  Level k is baked on the chart's grid of spacing
//   h_k = scale / (2^(k−1) · K),   K = kNodesPerCell,
// K nodes per lattice cell of its finest octave, in tiles of T×T cells baked
// the first time a pixel needs them, and sampled bilinearly (the smoothstep
// of value noise, sampled K times a cell, is matched within a few per cent
// of σ: tests/sim/surface_detail_test.cc).  The values come from the same
// 3-D noise, so neighbouring faces agree at their common edge and a
// cylinder's seam does not show.
//
// Geoms of other shapes (spheres, meshes, height fields) and geoms that move
// are evaluated per pixel, as before.  Tiles not used for the longest are
// freed past a memory budget; a tile baked again is the same, so a frame
// does not depend on what was baked before it.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <array>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "sim/procedural_noise.h"

namespace murk::sim {

class World;

/// A geom's surface in W, as MuJoCo describes it.
struct GeomSurface {
  enum class Shape { kOther, kPlane, kBox, kCylinder };
  Shape shape{Shape::kOther};  // kOther: no chart (another shape, or a geom that moves)
  Eigen::Isometry3d T_W_G{Eigen::Isometry3d::Identity()};
  /// MuJoCo's geom_size: half-extents (a plane's x, y; a box's x, y, z); a
  /// cylinder's (radius, half-length).
  Eigen::Vector3d size{Eigen::Vector3d::Zero()};
};

/// The surface of each geom of the world's model (kOther for the shapes
/// without a chart and for geoms on bodies that are not welded to the world).
std::vector<GeomSurface> GeomSurfaces(const World& world);

class SurfaceDetail {
  struct Chart;
  struct GeomCharts;
  struct Tile;
  struct TileKey {
    std::int32_t chart, level, ti, tj;
    bool operator==(const TileKey& o) const {
      return chart == o.chart && level == o.level && ti == o.ti && tj == o.tj;
    }
  };
  struct TileKeyHash {
    std::size_t operator()(const TileKey& k) const;
  };

 public:
  static constexpr int kNodesPerCell = 4;
  static constexpr int kTileCells = 32;

  /// n_d of geom g: ValueNoise3(seed, octaves) at p_W / scale_m[g], in units
  /// of its standard deviation (scale_m[g] ≤ 0: no detail).  `surfaces` may
  /// be shorter than scale_m (the rest are kOther).
  SurfaceDetail(std::uint64_t seed, int octaves, std::vector<GeomSurface> surfaces, std::vector<double> scale_m,
                std::size_t budget_bytes = std::size_t{256} << 20);
  ~SurfaceDetail();
  SurfaceDetail(const SurfaceDetail&) = delete;
  SurfaceDetail& operator=(const SurfaceDetail&) = delete;

  /// The camera's pose for the samples that follow (points in C).  Frees
  /// tiles past the budget, least recently used first.  Not while a
  /// Sampler samples.
  void BeginFrame(const Eigen::Isometry3d& T_W_C);
  /// n_d at p_W evaluated from the noise (no chart): for the geoms without
  /// charts, and the reference the bake is tested against.  `cache` (may be
  /// null) is carried from one sample to the next, as ValueNoise3's.
  float Evaluate(int geom, const Eigen::Vector3d& p_W, double octaves, ValueNoise3::Cache* cache = nullptr) const;
  /// The lattice of geom g's detail, m (0: no detail, or no such geom).
  double scale_m(int geom) const {
    return geom >= 0 && geom < static_cast<int>(scale_m_.size()) ? scale_m_[static_cast<std::size_t>(geom)] : 0.0;
  }

  /// Samples of the detail for one thread.  Samplers on several threads may
  /// sample at once: a tile is baked under a lock by whichever needs it
  /// first, the same tile either way.
  class Sampler {
   public:
    explicit Sampler(SurfaceDetail& detail);
    /// n_d at p_C, a point of geom g's surface in camera coordinates,
    /// band-limited to `octaves` (clamped to [0, octaves]).
    float operator()(int geom, const Eigen::Vector3f& p_C, float octaves);

   private:
    /// Level k (1…octaves) of `chart` at (a, b), bilinear between its nodes.
    float Level(int chart, int level, float a, float b);
    SurfaceDetail& detail_;
    // The tiles used last, direct-mapped by their key: pixels along a row
    // mostly share a tile, and the row after it the same few tiles.
    static constexpr int kCacheSlots = 256;
    std::array<std::pair<TileKey, const Tile*>, kCacheSlots> cache_;
    ValueNoise3::Cache direct_cache_;  // for the geoms without charts
  };

  std::size_t baked_bytes() const { return baked_bytes_; }

 private:
  /// The tile `key`, baked if it is not yet (under the lock).
  const Tile& FindTile(const TileKey& key);
  void Bake(const TileKey& key, Tile& tile) const;
  void Trim();

  ValueNoise3 noise_;
  int octaves_;
  std::vector<double> scale_m_;
  std::vector<GeomCharts> geoms_;
  std::vector<Chart> charts_;
  std::size_t budget_bytes_;
  std::size_t baked_bytes_{0};
  std::int64_t frame_{0};
  Eigen::Isometry3d T_W_C_{Eigen::Isometry3d::Identity()};
  std::mutex mutex_;  // guards tiles_, baked_bytes_ and the tiles' ages while samplers sample
  std::unordered_map<TileKey, std::unique_ptr<Tile>, TileKeyHash> tiles_;
};

}  // namespace murk::sim
