#include "sim/camera_system.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace murk::sim {
namespace {

std::int64_t FrameTime(std::int64_t k, double rate_hz) {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / rate_hz));
}

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::uint64_t Mix(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 11);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  return z ^ (z >> 27);
}

int MaxRenderSize(const CameraRig& rig, bool width) {
  const CameraGeometry v(rig.visible.intrinsics), t(rig.thermal.intrinsics);
  return width ? std::max(v.render_view().width, t.render_view().width)
               : std::max(v.render_view().height, t.render_view().height);
}

}  // namespace

CameraSystem::CameraSystem(const World& world, const CameraRig& rig,
                           const ObscurantParams& obscurants, const ThermalMaterialTable& materials,
                           const RenderParams& render, std::uint64_t seed)
    : rig_(rig),
      render_params_(render),
      renderer_(world.model(), MaxRenderSize(rig, true), MaxRenderSize(rig, false), render.shadows) {
  if (rig.visible.enabled) visible_ = std::make_unique<VisibleCamera>(rig.visible, Mix(seed, 1));
  if (rig.thermal.enabled) {
    std::vector<ThermalMaterial> per_geom;
    for (int g = 0; g < world.geom_count(); ++g) per_geom.push_back(materials.Find(world.GeomMaterial(g)));
    thermal_ = std::make_unique<ThermalCamera>(rig.thermal, materials.air_temperature_c,
                                               std::move(per_geom), Mix(seed, 2));
  }
  if (obscurants.fog.enabled) fog_ = std::make_unique<FogField>(obscurants.fog, Mix(seed, 3));
  if (obscurants.dust.enabled) dust_ = std::make_unique<DustCloud>(obscurants.dust, Mix(seed, 4));
  dust_t_ns_ = world.time_ns();
}

Eigen::Isometry3d CameraSystem::T_W_C(const World& world, const CameraMount& mount) const {
  const VehicleState s = world.State();
  Eigen::Isometry3d T_W_B = Eigen::Isometry3d::Identity();
  T_W_B.linear() = s.q_W_B.toRotationMatrix();
  T_W_B.translation() = s.p_W_B;
  return T_W_B * mount.T_B_C();
}

ImagingConditions CameraSystem::Conditions(const World& world, const CameraMount& mount) const {
  ImagingConditions c;
  c.T_W_C = T_W_C(world, mount);
  c.t_s = ToSeconds(world.time_ns());
  c.fog = fog_.get();
  c.dust = dust_.get();
  c.led = world.Light(render_params_.led_light);
  c.dust_free = dust_free_twins_;
  return c;
}

void CameraSystem::AdvanceDust(const World& world) {
  if (!dust_) return;
  // In steps of at most 20 ms since the last frame (the vehicle's state of
  // now stands for the whole interval).
  const std::int64_t t = world.time_ns();
  constexpr std::int64_t kMaxStep = 20'000'000;
  while (dust_t_ns_ < t) {
    const std::int64_t dt = std::min(kMaxStep, t - dust_t_ns_);
    dust_->Step(ToSeconds(dt), world.State().p_W_B, world.ThrustRatio(), world.ground_height_m());
    dust_t_ns_ += dt;
  }
}

CameraFrame CameraSystem::CaptureVisible(const World& world) {
  AdvanceDust(world);
  const ImagingConditions c = Conditions(world, rig_.visible.mount);
  RenderView view = visible_->geometry().render_view();
  view.T_W_C = c.T_W_C;
  cv::Mat rgb, depth;
  auto start = std::chrono::steady_clock::now();
  renderer_.RenderColor(world.model(), world.data(), view, &rgb, &depth);
  visible_timing_.render_ms = MsSince(start);
  start = std::chrono::steady_clock::now();
  CameraFrame f = visible_->Form(rgb, depth, c, world.time_ns());
  visible_timing_.formation_ms = MsSince(start);
  return f;
}

CameraFrame CameraSystem::CaptureThermal(const World& world) {
  AdvanceDust(world);
  const ImagingConditions c = Conditions(world, rig_.thermal.mount);
  auto start = std::chrono::steady_clock::now();
  cv::Mat ids, depth;
  if (!thermal_->Frozen(world.time_ns())) {  // a frozen frame needs no render
    RenderView view = thermal_->geometry().render_view();
    view.T_W_C = c.T_W_C;
    renderer_.RenderGeomIds(world.model(), world.data(), view, &ids, &depth);
  }
  thermal_timing_.render_ms = MsSince(start);
  start = std::chrono::steady_clock::now();
  CameraFrame f = thermal_->Form(ids, depth, c, world.time_ns());
  thermal_timing_.formation_ms = MsSince(start);
  return f;
}

void CameraSystem::ForceFfc(std::int64_t t_ns) {
  if (thermal_) thermal_->ForceFfc(t_ns);
}

std::vector<CameraFrame> CameraSystem::Step(const World& world) {
  std::vector<CameraFrame> frames;
  const std::int64_t t = world.time_ns();
  if (visible_ && t >= FrameTime(visible_frames_, rig_.visible.rate_hz)) {
    frames.push_back(CaptureVisible(world));
    while (FrameTime(visible_frames_, rig_.visible.rate_hz) <= t) ++visible_frames_;
  }
  if (thermal_ && t >= FrameTime(thermal_frames_, rig_.thermal.rate_hz)) {
    frames.push_back(CaptureThermal(world));
    while (FrameTime(thermal_frames_, rig_.thermal.rate_hz) <= t) ++thermal_frames_;
  }
  return frames;
}

}  // namespace murk::sim
