#include "sim/surface_detail.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "target_board.h"

namespace murk::sim {
namespace {

constexpr double kScale = 0.1;
constexpr int kOctaves = 4;

// A tilted box, an upright cylinder and a floor plane: geoms 0, 1, 2.
std::vector<GeomSurface> Shapes() {
  GeomSurface box, cylinder, plane;
  box.shape = GeomSurface::Shape::kBox;
  box.T_W_G = Eigen::Translation3d(2.0, -1.0, 0.7) * Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized());
  box.size = {0.6, 0.25, 1.1};
  cylinder.shape = GeomSurface::Shape::kCylinder;
  cylinder.T_W_G = Eigen::Translation3d(-1.5, 2.0, 1.0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY());
  cylinder.size = {0.35, 0.8, 0.0};
  plane.shape = GeomSurface::Shape::kPlane;
  plane.T_W_G = Eigen::Isometry3d::Identity();
  plane.size = {10.0, 10.0, 0.1};
  return {box, cylinder, plane};
}

// A uniformly drawn point on geom g's surface (its local frame), on or near
// its edges one time in four.
Eigen::Vector3d SurfacePoint(const GeomSurface& s, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const bool edge = std::uniform_int_distribution<int>(0, 3)(rng) == 0;
  auto near_edge = [&](double half) { return edge ? std::copysign(half * (1.0 - 1e-3 * std::abs(unit(rng))), unit(rng)) : half * unit(rng); };
  switch (s.shape) {
    case GeomSurface::Shape::kBox: {
      Eigen::Vector3d q(s.size.x() * unit(rng), s.size.y() * unit(rng), s.size.z() * unit(rng));
      const int i = std::uniform_int_distribution<int>(0, 2)(rng);
      q[i] = unit(rng) > 0 ? s.size[i] : -s.size[i];
      const int j = (i + 1) % 3;
      q[j] = near_edge(s.size[j]);
      return q;
    }
    case GeomSurface::Shape::kCylinder: {
      if (unit(rng) > 0.6) return {0.7 * s.size.x() * unit(rng), 0.7 * s.size.x() * unit(rng), unit(rng) > 0 ? s.size.y() : -s.size.y()};
      const double phi = edge ? M_PI - 1e-4 * unit(rng) : M_PI * unit(rng);  // the seam at φ = ±π
      return {s.size.x() * std::cos(phi), s.size.x() * std::sin(phi), s.size.y() * unit(rng)};
    }
    default:
      return {4.0 * unit(rng), 4.0 * unit(rng), 0.0};
  }
}

// The baked detail is the noise: at random points of every chart, its
// edges and a cylinder's seam, for every band limit, it differs from the
// per-pixel evaluation by a few per cent of σ (bilinear between K = 4
// nodes per cell of the finest octave, against the noise's smoothstep).
TEST(SurfaceDetail, BakedDetailMatchesTheNoiseOnEveryChart) {
  const std::vector<GeomSurface> shapes = Shapes();
  SurfaceDetail detail(11, kOctaves, shapes, {kScale, kScale, kScale});
  const Eigen::Isometry3d T_W_C = Eigen::Translation3d(0.3, 0.2, 2.0) * Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitX());
  detail.BeginFrame(T_W_C);
  SurfaceDetail::Sampler sample(detail);
  std::mt19937 rng(3);
  for (int g = 0; g < 3; ++g) {
    double sum_sq = 0.0, sum_ref_sq = 0.0, worst = 0.0;
    const int n = 20000;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d p_W = shapes[g].T_W_G * SurfacePoint(shapes[g], rng);
      const double octaves = std::uniform_real_distribution<double>(0.0, kOctaves + 0.5)(rng);
      const Eigen::Vector3f p_C = (T_W_C.inverse() * p_W).cast<float>();
      const double reference = detail.Evaluate(g, p_W, octaves);
      const double baked = sample(g, p_C, static_cast<float>(octaves));
      sum_sq += (baked - reference) * (baked - reference);
      sum_ref_sq += reference * reference;
      worst = std::max(worst, std::abs(baked - reference));
    }
    const double rms = std::sqrt(sum_sq / n), sigma = std::sqrt(sum_ref_sq / n);
    std::printf("geom %d: detail rms %.3f sigma, baked minus evaluated: rms %.4f, worst %.3f\n", g, sigma, rms, worst);
    EXPECT_LT(rms, 0.04);
    EXPECT_LT(worst, 0.25);
    EXPECT_GT(sigma, 0.5);  // the reference is not flat
  }
}

// A geom without a chart (another shape, or one that moves) is evaluated
// per pixel: bit for bit the noise.
TEST(SurfaceDetail, GeomsWithoutAChartAreEvaluatedPerPixel) {
  SurfaceDetail detail(11, kOctaves, {GeomSurface{}}, {kScale});
  const Eigen::Isometry3d T_W_C = Eigen::Translation3d(0.5, 0.0, 1.0) * Eigen::Isometry3d::Identity();
  detail.BeginFrame(T_W_C);
  const Eigen::Vector3f p_C(0.1f, -0.2f, 1.5f);
  EXPECT_EQ(SurfaceDetail::Sampler(detail)(0, p_C, 2.5f), detail.Evaluate(0, T_W_C * p_C.cast<double>(), 2.5f));
  EXPECT_EQ(detail.baked_bytes(), 0u);
  SurfaceDetail none(11, kOctaves, Shapes(), {0.0, 0.0, 0.0});  // no detail on any
  none.BeginFrame(T_W_C);
  EXPECT_EQ(SurfaceDetail::Sampler(none)(2, p_C, 3.0f), 0.0f);
}

// Past its budget the bake frees the tiles used least recently; baked
// again, they are the same, so a frame does not depend on the frames before.
TEST(SurfaceDetail, TilesFreedPastTheBudgetAreBakedAgainTheSame) {
  const std::vector<GeomSurface> shapes = Shapes();
  SurfaceDetail roomy(5, kOctaves, shapes, {kScale, kScale, kScale});
  SurfaceDetail tight(5, kOctaves, shapes, {kScale, kScale, kScale}, 64 * 1024);
  std::mt19937 rng(9);
  std::vector<std::pair<Eigen::Vector3f, float>> samples;
  for (int k = 0; k < 3000; ++k)
    samples.emplace_back(SurfacePoint(shapes[2], rng).cast<float>(), 3.5f);  // the plane, T_W_C = I
  std::size_t peak = 0;
  for (int frame = 0; frame < 3; ++frame) {
    roomy.BeginFrame(Eigen::Isometry3d::Identity());
    tight.BeginFrame(Eigen::Isometry3d::Identity());
    SurfaceDetail::Sampler from_tight(tight), from_roomy(roomy);
    for (const auto& [p, o] : samples) ASSERT_EQ(from_tight(2, p, o), from_roomy(2, p, o));
    peak = std::max(peak, tight.baked_bytes());
  }
  tight.BeginFrame(Eigen::Isometry3d::Identity());
  EXPECT_LE(tight.baked_bytes(), 64u * 1024u);
  EXPECT_GT(peak, 64u * 1024u);  // it did go past, and was trimmed
  EXPECT_GT(roomy.baked_bytes(), tight.baked_bytes());
}

// The world's static boxes get charts; the vehicle's geoms, which move, do not.
TEST(SurfaceDetail, OnlyTheWorldsStaticPlanesBoxesAndCylindersHaveCharts) {
  const World world = testing::TargetBoardWorld();
  const std::vector<GeomSurface> surfaces = GeomSurfaces(world);
  ASSERT_EQ(static_cast<int>(surfaces.size()), world.geom_count());
  int boxes = 0, others = 0;
  for (const GeomSurface& s : surfaces) {
    boxes += s.shape == GeomSurface::Shape::kBox;
    others += s.shape == GeomSurface::Shape::kOther;
  }
  EXPECT_GE(boxes, 2);   // the board's two halves
  EXPECT_GE(others, 1);  // the vehicle
}

}  // namespace
}  // namespace murk::sim
