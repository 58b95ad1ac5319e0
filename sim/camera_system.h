// The simulated cameras together: one renderer, the visible and the thermal
// camera, fog and dust.  Called on every physics step, it forms each
// camera's frame when that camera's next exposure time has come (frame k at
// round(k·10⁹/rate) ns, on the first physics tick at or after it: images
// are stamped on the IMU clock).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "models/camera_rig.h"
#include "models/thermal_materials.h"
#include "sim/obscurants.h"
#include "sim/renderer.h"
#include "sim/thermal_camera.h"
#include "sim/visible_camera.h"
#include "sim/world.h"

namespace murk::sim {

struct RenderParams {
  bool shadows{false};  // software rendering costs about 4× more with them
  std::string led_light{"led"};  // the vehicle light that lights dust

  template <class V>
  void Visit(V& v) {
    v("shadows", shadows);
    v("led_light", led_light);
  }
};

/// Where the time of one frame went (ms).
struct FrameTiming {
  double render_ms{0.0};
  double formation_ms{0.0};
};

class CameraSystem {
 public:
  CameraSystem(const World& world, const CameraRig& rig, const ObscurantParams& obscurants,
               const ThermalMaterialTable& materials, const RenderParams& render, std::uint64_t seed);

  /// Frames due at the world's current time (0, 1 or 2), after advancing the dust.
  std::vector<CameraFrame> Step(const World& world);

  /// Forms a frame of one camera now, whatever its schedule.
  CameraFrame CaptureVisible(const World& world);
  CameraFrame CaptureThermal(const World& world);
  void ForceFfc(std::int64_t t_ns);
  /// Whether frames carry their dust-free twin (CameraFrame::dust_free): for
  /// measuring what the dust does, it costs a second sensor pass per frame.
  void set_dust_free_twins(bool on) { dust_free_twins_ = on; }

  bool visible_enabled() const { return visible_ != nullptr; }
  bool thermal_enabled() const { return thermal_ != nullptr; }
  const VisibleCamera* visible() const { return visible_.get(); }
  const ThermalCamera* thermal() const { return thermal_.get(); }
  Renderer& renderer() { return renderer_; }
  const FrameTiming& last_visible_timing() const { return visible_timing_; }
  const FrameTiming& last_thermal_timing() const { return thermal_timing_; }
  const DustCloud* dust() const { return dust_.get(); }

  /// The pose of a camera in W now.
  Eigen::Isometry3d T_W_C(const World& world, const CameraMount& mount) const;

 private:
  ImagingConditions Conditions(const World& world, const CameraMount& mount) const;
  void AdvanceDust(const World& world);

  CameraRig rig_;
  RenderParams render_params_;
  Renderer renderer_;
  std::unique_ptr<VisibleCamera> visible_;
  std::unique_ptr<ThermalCamera> thermal_;
  std::unique_ptr<FogField> fog_;
  std::unique_ptr<DustCloud> dust_;
  std::int64_t dust_t_ns_{0};  // time the dust has been advanced to
  std::int64_t visible_frames_{0}, thermal_frames_{0};
  FrameTiming visible_timing_, thermal_timing_;
  bool dust_free_twins_{false};
};

}  // namespace murk::sim
