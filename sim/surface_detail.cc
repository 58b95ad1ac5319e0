#include "sim/surface_detail.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "sim/world.h"

namespace murk::sim {
namespace {

constexpr double kNoiseSigma = 0.3;  // ValueNoise3's standard deviation
constexpr int kNodes = SurfaceDetail::kTileCells + 1;  // per tile side: the cells' corners

constexpr int kTileShift = 5;  // kTileCells = 2^kTileShift
static_assert(SurfaceDetail::kTileCells == 1 << kTileShift);

// ⌊x⌋ for |x| < 2³¹ (std::floor is a call into libm without SSE4.1).
inline int Floor(float x) {
  const int t = static_cast<int>(x);  // toward zero
  return t - (static_cast<float>(t) > x);
}

}  // namespace

/// A chart of geom `geom`: `face` picks the surface (a plane: 0; a box: 2·axis
/// + (side > 0); a cylinder: 0 side, 1 bottom cap, 2 top cap).
struct SurfaceDetail::Chart {
  int geom;
  int face;
  std::array<float, 8> inverse_spacing;  // 1/h_k for level k = 1…8 (index k − 1)

  /// The chart's point (a, b) in the geom's frame.
  Eigen::Vector3d Point(GeomSurface::Shape shape, const Eigen::Vector3d& size, double a, double b) const {
    switch (shape) {
      case GeomSurface::Shape::kPlane:
        return {a, b, 0.0};
      case GeomSurface::Shape::kBox: {
        const int i = face / 2, j = (i + 1) % 3, k = (i + 2) % 3;
        Eigen::Vector3d q;
        q[i] = face % 2 ? size[i] : -size[i];
        q[j] = a;
        q[k] = b;
        return q;
      }
      case GeomSurface::Shape::kCylinder:
        if (face == 0) return {size[0] * std::cos(a / size[0]), size[0] * std::sin(a / size[0]), b};
        return {a, b, face == 1 ? -size[1] : size[1]};
      case GeomSurface::Shape::kOther:
        break;
    }
    return Eigen::Vector3d::Zero();
  }
};

/// A geom's surface and, per frame, its pose relative to the camera.
struct SurfaceDetail::GeomCharts {
  GeomSurface surface;
  int first_chart{-1};  // -1: evaluated per pixel
  Eigen::Matrix3f R_G_C;
  Eigen::Vector3f t_G_C;
  Eigen::Vector3f size;
};

struct SurfaceDetail::Tile {
  std::int64_t last_used{0};
  std::array<float, kNodes * kNodes> node;  // row b, column a
};

std::size_t SurfaceDetail::TileKeyHash::operator()(const TileKey& k) const {
  std::uint64_t h = static_cast<std::uint32_t>(k.chart) * 0x9E3779B97F4A7C15ULL;
  h ^= (static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.ti)) << 32 | static_cast<std::uint32_t>(k.tj)) +
       0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
  return static_cast<std::size_t>(h ^ (static_cast<std::uint64_t>(k.level) << 59));
}

std::vector<GeomSurface> GeomSurfaces(const World& world) {
  const mjModel* m = world.model();
  const mjData* d = world.data();
  std::vector<GeomSurface> surfaces(static_cast<std::size_t>(m->ngeom));
  for (int g = 0; g < m->ngeom; ++g) {
    const int body = m->geom_bodyid[g];
    if (m->body_weldid[body] != 0 || m->body_mocapid[body] >= 0) continue;  // it moves
    GeomSurface& s = surfaces[static_cast<std::size_t>(g)];
    switch (m->geom_type[g]) {
      case mjGEOM_PLANE: s.shape = GeomSurface::Shape::kPlane; break;
      case mjGEOM_BOX: s.shape = GeomSurface::Shape::kBox; break;
      case mjGEOM_CYLINDER: s.shape = GeomSurface::Shape::kCylinder; break;
      default: continue;
    }
    s.T_W_G.translation() = Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * g);
    s.T_W_G.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->geom_xmat + 9 * g);
    s.size = Eigen::Map<const Eigen::Vector3d>(m->geom_size + 3 * g);
  }
  return surfaces;
}

SurfaceDetail::SurfaceDetail(std::uint64_t seed, int octaves, std::vector<GeomSurface> surfaces,
                             std::vector<double> scale_m, std::size_t budget_bytes)
    : noise_(seed, octaves),
      octaves_(std::clamp(octaves, 1, 8)),
      scale_m_(std::move(scale_m)),
      geoms_(scale_m_.size()),
      budget_bytes_(budget_bytes) {
  for (std::size_t g = 0; g < geoms_.size(); ++g) {
    GeomCharts& gc = geoms_[g];
    if (g < surfaces.size()) gc.surface = surfaces[g];
    gc.size = gc.surface.size.cast<float>();
    const int faces = gc.surface.shape == GeomSurface::Shape::kPlane    ? 1
                      : gc.surface.shape == GeomSurface::Shape::kBox      ? 6
                      : gc.surface.shape == GeomSurface::Shape::kCylinder ? 3
                                                                          : 0;
    if (faces == 0 || scale_m_[g] <= 0.0) continue;
    gc.first_chart = static_cast<int>(charts_.size());
    for (int f = 0; f < faces; ++f) {
      Chart c{static_cast<int>(g), f, {}};
      for (int k = 1; k <= 8; ++k)
        c.inverse_spacing[static_cast<std::size_t>(k - 1)] =
            static_cast<float>(std::ldexp(1.0, k - 1) * kNodesPerCell / scale_m_[g]);
      charts_.push_back(c);
    }
  }
}

SurfaceDetail::~SurfaceDetail() = default;

void SurfaceDetail::BeginFrame(const Eigen::Isometry3d& T_W_C) {
  ++frame_;
  T_W_C_ = T_W_C;
  for (GeomCharts& gc : geoms_) {
    if (gc.first_chart < 0) continue;
    const Eigen::Isometry3d T_G_C = gc.surface.T_W_G.inverse() * T_W_C;
    gc.R_G_C = T_G_C.linear().cast<float>();
    gc.t_G_C = T_G_C.translation().cast<float>();
  }
  if (baked_bytes_ > budget_bytes_) Trim();
}

void SurfaceDetail::Trim() {
  std::vector<std::pair<std::int64_t, TileKey>> by_age;
  by_age.reserve(tiles_.size());
  for (const auto& [key, tile] : tiles_) by_age.emplace_back(tile->last_used, key);
  std::sort(by_age.begin(), by_age.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& [age, key] : by_age) {
    if (baked_bytes_ <= budget_bytes_ / 2) break;
    tiles_.erase(key);
    baked_bytes_ -= sizeof(Tile);
  }
}

float SurfaceDetail::Evaluate(int geom, const Eigen::Vector3d& p_W, double octaves, ValueNoise3::Cache* cache) const {
  const double scale = scale_m(geom);
  if (scale <= 0.0) return 0.0f;
  return static_cast<float>(noise_(p_W / scale, std::clamp(octaves, 0.0, double(octaves_)), cache) / kNoiseSigma);
}

SurfaceDetail::Sampler::Sampler(SurfaceDetail& detail) : detail_(detail) {
  cache_.fill({TileKey{-1, 0, 0, 0}, nullptr});
}

float SurfaceDetail::Sampler::operator()(int geom, const Eigen::Vector3f& p_C, float octaves) {
  const GeomCharts& gc = detail_.geoms_[static_cast<std::size_t>(geom)];
  const int n_octaves = detail_.octaves_;
  if (gc.first_chart < 0) return detail_.Evaluate(geom, detail_.T_W_C_ * p_C.cast<double>(), octaves, &direct_cache_);
  // The chart the point lies on, and its parameters there.
  const Eigen::Vector3f q = gc.R_G_C * p_C + gc.t_G_C;
  int chart = gc.first_chart;
  float a = q.x(), b = q.y();
  if (gc.surface.shape == GeomSurface::Shape::kBox) {
    int i = 0;  // the face: the axis along which q is nearest the box's side
    for (int k = 1; k < 3; ++k)
      if (std::abs(q[k]) * gc.size[i] > std::abs(q[i]) * gc.size[k]) i = k;
    chart += 2 * i + (q[i] > 0.0f);
    a = q[(i + 1) % 3];
    b = q[(i + 2) % 3];
  } else if (gc.surface.shape == GeomSurface::Shape::kCylinder) {
    const float r = gc.size.x(), h = gc.size.y();
    const float r_xy = std::hypot(q.x(), q.y());
    if (r_xy * h >= std::abs(q.z()) * r) {
      a = r * std::atan2(q.y(), q.x());
      b = q.z();
    } else {
      chart += q.z() > 0.0f ? 2 : 1;
    }
  }
  const float o = std::clamp(octaves, 0.0f, static_cast<float>(n_octaves));
  const int l = std::min(static_cast<int>(o), n_octaves - 1);
  const float f = o - static_cast<float>(l);
  const float lower = l > 0 ? Level(chart, l, a, b) : 0.0f;
  return f > 0.0f ? lower + f * (Level(chart, l + 1, a, b) - lower) : lower;
}

float SurfaceDetail::Sampler::Level(int chart, int level, float a, float b) {
  const float inv_h =
      detail_.charts_[static_cast<std::size_t>(chart)].inverse_spacing[static_cast<std::size_t>(level - 1)];
  const float x = a * inv_h, y = b * inv_h;
  const int i = Floor(x), j = Floor(y);
  // The tile and the cell in it (>> of a negative int is floor division).
  const TileKey key{chart, level, i >> kTileShift, j >> kTileShift};
  std::pair<TileKey, const Tile*>& last =
      cache_[static_cast<std::size_t>((key.ti * 5 + key.tj * 3 + key.level * 17 + chart * 29) & (kCacheSlots - 1))];
  if (!last.second || !(last.first == key)) last = {key, &detail_.FindTile(key)};
  const int ii = i & (kTileCells - 1), jj = j & (kTileCells - 1);
  const float* n0 = last.second->node.data() + jj * kNodes + ii;
  const float* n1 = n0 + kNodes;
  const float u = x - static_cast<float>(i), v = y - static_cast<float>(j);
  const float top = n0[0] + u * (n0[1] - n0[0]);
  const float bottom = n1[0] + u * (n1[1] - n1[0]);
  return top + v * (bottom - top);
}

const SurfaceDetail::Tile& SurfaceDetail::FindTile(const TileKey& key) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::unique_ptr<Tile>& tile = tiles_[key];
  if (!tile) {
    tile = std::make_unique<Tile>();
    Bake(key, *tile);
    baked_bytes_ += sizeof(Tile);
  }
  tile->last_used = frame_;
  return *tile;
}

void SurfaceDetail::Bake(const TileKey& key, Tile& tile) const {
  const Chart& c = charts_[static_cast<std::size_t>(key.chart)];
  const GeomCharts& gc = geoms_[static_cast<std::size_t>(c.geom)];
  const double h = 1.0 / c.inverse_spacing[static_cast<std::size_t>(key.level - 1)];
  ValueNoise3::Cache cache;  // neighbouring nodes share lattice cells
  for (int jj = 0; jj < kNodes; ++jj)
    for (int ii = 0; ii < kNodes; ++ii) {
      const double a = (key.ti * kTileCells + ii) * h, b = (key.tj * kTileCells + jj) * h;
      const Eigen::Vector3d p_W = gc.surface.T_W_G * c.Point(gc.surface.shape, gc.surface.size, a, b);
      tile.node[static_cast<std::size_t>(jj * kNodes + ii)] =
          static_cast<float>(noise_(p_W / scale_m_[static_cast<std::size_t>(c.geom)], key.level, &cache) / kNoiseSigma);
    }
}

}  // namespace murk::sim
