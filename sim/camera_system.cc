#include "sim/camera_system.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <mutex>

#include "models/cpu_clock.h"
#include "models/serial_worker.h"

namespace murk::sim {

// One camera's renderer and the work of its frames, in order
// (models/serial_worker.h).  Concurrent: the renderer (its OSMesa context)
// is made, used and freed on the lane's thread.  Scenes come from a small
// pool, so the physics runs at most that many frames ahead.
class CameraLane {
 public:
  using Job = std::function<CameraFrame(Renderer&, RenderScene&)>;

  CameraLane(const mjModel_* model, RenderView largest, bool shadows, bool concurrent)
      : worker_(concurrent) {
    for (int i = 0; i < (concurrent ? kScenes : 1); ++i) {
      scenes_.push_back(std::make_unique<RenderScene>(model));
      free_.push_back(scenes_.back().get());
    }
    std::promise<void> ready;  // a failure to make the renderer is the constructor's
    worker_.Post([&] {
      try {
        renderer_ = std::make_unique<Renderer>(model, largest.width, largest.height, shadows);
        ready.set_value();
      } catch (...) {
        ready.set_exception(std::current_exception());
      }
    });
    ready.get_future().get();
  }

  ~CameraLane() {
    worker_.Post([this] { renderer_.reset(); });  // its GL objects, on the thread they belong to
    worker_.Finish();
  }

  /// Takes the scene of the world now and queues `job` to render and form
  /// a frame from it.
  std::future<CameraFrame> Submit(const World& world, Job job) {
    RenderScene* scene = AcquireScene();
    scene->Update(world.model(), world.data());
    auto promise = std::make_shared<std::promise<CameraFrame>>();
    std::future<CameraFrame> frame = promise->get_future();
    worker_.Post([this, scene, promise, job = std::move(job)] {
      try {
        promise->set_value(job(*renderer_, *scene));
      } catch (...) {
        promise->set_exception(std::current_exception());
      }
      ReleaseScene(scene);
    });
    return frame;
  }

  /// Queues `task` after the frames already in the lane.
  void Post(std::function<void()> task) { worker_.Post(std::move(task)); }

 private:
  static constexpr int kScenes = 3;

  RenderScene* AcquireScene() {
    std::unique_lock<std::mutex> lock(mutex_);
    released_.wait(lock, [&] { return !free_.empty(); });
    RenderScene* scene = free_.back();
    free_.pop_back();
    return scene;
  }

  void ReleaseScene(RenderScene* scene) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      free_.push_back(scene);
    }
    released_.notify_all();
  }

  std::unique_ptr<Renderer> renderer_;
  std::vector<std::unique_ptr<RenderScene>> scenes_;
  std::mutex mutex_;
  std::condition_variable released_;
  std::vector<RenderScene*> free_;
  SerialWorker worker_;  // last: its thread stops before the members above go
};

namespace {

std::int64_t FrameTime(std::int64_t k, double rate_hz) {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(k) * 1e9 / rate_hz));
}

std::uint64_t Mix(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 11);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  return z ^ (z >> 27);
}

}  // namespace

CameraSystem::CameraSystem(const World& world, const CameraRig& rig,
                           const ObscurantParams& obscurants, const ThermalMaterialTable& materials,
                           const RenderParams& render, std::uint64_t seed, bool concurrent)
    : rig_(rig), render_params_(render), concurrent_(concurrent) {
  if (rig.visible.enabled) {
    visible_ = std::make_unique<VisibleCamera>(rig.visible, Mix(seed, 1));
    visible_lane_ = std::make_unique<CameraLane>(world.model(), VisibleRenderView(), render.shadows, concurrent);
  }
  if (rig.thermal.enabled) {
    std::vector<ThermalMaterial> per_geom;
    for (int g = 0; g < world.geom_count(); ++g) per_geom.push_back(materials.Find(world.GeomMaterial(g)));
    thermal_ = std::make_unique<ThermalCamera>(rig.thermal, materials.air_temperature_c,
                                               std::move(per_geom), GeomSurfaces(world), Mix(seed, 2));
    thermal_lane_ = std::make_unique<CameraLane>(world.model(), thermal_->geometry().render_view(),
                                                 render.shadows, concurrent);
  }
  if (obscurants.fog.enabled) fog_ = std::make_unique<FogField>(obscurants.fog, Mix(seed, 3));
  if (obscurants.dust.enabled) dust_ = std::make_shared<DustCloud>(obscurants.dust, Mix(seed, 4));
  dust_t_ns_ = world.time_ns();
}

CameraSystem::~CameraSystem() = default;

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
  // v_C = R_C_W·(v_W + R_W_B·(ω_B × t_B_C)),  ω_C = R_C_B·ω_B.
  const VehicleState s = world.State();
  const Eigen::Isometry3d T_B_C = mount.T_B_C();
  const Eigen::Matrix3d R_W_B = s.q_W_B.toRotationMatrix();
  c.twist.v_C = c.T_W_C.linear().transpose() * (s.v_W + R_W_B * s.omega_B.cross(T_B_C.translation()));
  c.twist.omega_C = T_B_C.linear().transpose() * s.omega_B;
  c.fog = fog_.get();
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

std::shared_ptr<const DustCloud> CameraSystem::DustNow() const {
  if (!dust_) return nullptr;
  if (!concurrent_) return dust_;
  return std::make_shared<const DustCloud>(*dust_);
}

PendingFrame CameraSystem::Start(const World& world, CameraId camera, const CameraMount& mount,
                                 CameraLane& lane, const std::shared_ptr<const DustCloud>& dust,
                                 RenderFn render, FormFn form) {
  ImagingConditions c = Conditions(world, mount);
  const std::int64_t t_ns = world.time_ns();
  const std::int64_t stamp_ns = t_ns + ToNanoseconds(mount.time_offset_s);
  return {camera, stamp_ns, lane.Submit(world, [c, dust, t_ns, stamp_ns, render, form](Renderer& r, RenderScene& scene) {
            // The dust as it was at the frame's tick; CPU times of both stages.
            ImagingConditions with_dust = c;
            with_dust.dust = dust.get();
            const double start_ms = ThreadCpuMs();
            cv::Mat image, depth;
            render(r, scene, with_dust, t_ns, &image, &depth);
            const double rendered_ms = ThreadCpuMs();
            CameraFrame frame = form(image, depth, with_dust, t_ns);
            frame.render_cpu_ms = rendered_ms - start_ms;
            frame.formation_cpu_ms = ThreadCpuMs() - rendered_ms;
            frame.exposure_ns = t_ns;
            frame.image.t_ns = stamp_ns;
            if (!frame.dust_free.data.empty()) frame.dust_free.t_ns = stamp_ns;
            return frame;
          })};
}

RenderView CameraSystem::VisibleRenderView() const {
  return Supersampled(visible_->geometry().render_view(), render_params_.visible_supersample);
}

PendingFrame CameraSystem::StartVisible(const World& world, const std::shared_ptr<const DustCloud>& dust) {
  return Start(
      world, CameraId::kVisible, rig_.visible.mount, *visible_lane_, dust,
      [this](Renderer& r, RenderScene& scene, const ImagingConditions& c, std::int64_t, cv::Mat* rgb, cv::Mat* depth) {
        RenderView view = VisibleRenderView();
        view.T_W_C = c.T_W_C;
        r.RenderColor(scene, view, rgb, depth);
        if (render_params_.visible_supersample > 1) {
          // Each pixel the mean of its s × s samples (depth too: the mean Z
          // over the pixel's footprint).
          const RenderView& base = visible_->geometry().render_view();
          cv::resize(*rgb, *rgb, cv::Size(base.width, base.height), 0, 0, cv::INTER_AREA);
          cv::resize(*depth, *depth, cv::Size(base.width, base.height), 0, 0, cv::INTER_AREA);
        }
      },
      [this](const cv::Mat& rgb, const cv::Mat& depth, const ImagingConditions& c, std::int64_t t_ns) {
        return visible_->Form(rgb, depth, c, t_ns);
      });
}

PendingFrame CameraSystem::StartThermal(const World& world, const std::shared_ptr<const DustCloud>& dust) {
  return Start(
      world, CameraId::kThermal, rig_.thermal.mount, *thermal_lane_, dust,
      [this](Renderer& r, RenderScene& scene, const ImagingConditions& c, std::int64_t t_ns, cv::Mat* ids,
             cv::Mat* depth) {
        if (thermal_->Frozen(t_ns)) return;  // a frozen frame needs no render
        RenderView view = thermal_->geometry().render_view();
        view.T_W_C = c.T_W_C;
        r.RenderGeomIds(scene, view, ids, depth);
      },
      [this](const cv::Mat& ids, const cv::Mat& depth, const ImagingConditions& c, std::int64_t t_ns) {
        return thermal_->Form(ids, depth, c, t_ns);
      });
}

CameraFrame CameraSystem::CaptureVisible(const World& world) {
  AdvanceDust(world);
  return StartVisible(world, DustNow()).frame.get();
}

CameraFrame CameraSystem::CaptureThermal(const World& world) {
  AdvanceDust(world);
  return StartThermal(world, DustNow()).frame.get();
}

void CameraSystem::ForceFfc(std::int64_t t_ns) {
  if (thermal_) thermal_lane_->Post([this, t_ns] { thermal_->ForceFfc(t_ns); });
}

std::vector<PendingFrame> CameraSystem::Step(const World& world) {
  std::vector<PendingFrame> frames;
  const std::int64_t t = world.time_ns();
  const bool visible_due = visible_ && t >= FrameTime(visible_frames_, rig_.visible.rate_hz);
  const bool thermal_due = thermal_ && t >= FrameTime(thermal_frames_, rig_.thermal.rate_hz);
  if (!visible_due && !thermal_due) return frames;
  AdvanceDust(world);
  const std::shared_ptr<const DustCloud> dust = DustNow();  // one copy for both cameras
  if (visible_due) {
    frames.push_back(StartVisible(world, dust));
    while (FrameTime(visible_frames_, rig_.visible.rate_hz) <= t) ++visible_frames_;
  }
  if (thermal_due) {
    frames.push_back(StartThermal(world, dust));
    while (FrameTime(thermal_frames_, rig_.thermal.rate_hz) <= t) ++thermal_frames_;
  }
  return frames;
}

}  // namespace murk::sim
