#include "sim/renderer.h"

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "sim/mujoco_error.h"

namespace murk::sim {

struct RenderScene::Impl {
  mjvScene scene;
  mjvOption option;
  mjvCamera camera;
  bool made{false};

  ~Impl() {
    if (made) mjv_freeScene(&scene);
  }
};

RenderScene::RenderScene(const mjModel* model) : impl_(std::make_unique<Impl>()) {
  InstallMujocoErrorHandlers();
  mjv_defaultScene(&impl_->scene);
  mjv_makeScene(model, &impl_->scene, 20000);
  impl_->made = true;
  mjv_defaultOption(&impl_->option);
  impl_->option.geomgroup[Renderer::kHiddenGroup] = 0;
  mjv_defaultCamera(&impl_->camera);
}

RenderScene::~RenderScene() = default;

void RenderScene::Update(const mjModel* model, const mjData* data) {
  mjv_updateScene(model, const_cast<mjData*>(data), &impl_->option, nullptr, &impl_->camera, mjCAT_ALL,
                  &impl_->scene);
}

struct Renderer::Impl {
  OSMesaContext gl{nullptr};
  std::vector<unsigned char> gl_buffer;
  mjModel* model{nullptr};  // a copy for the render context: offscreen size, no samples
  std::unique_ptr<RenderScene> live;  // for renders of the live model and data
  mjrContext context;
  std::vector<unsigned char> rgba;
  std::vector<std::uint32_t> depth_stencil;
  bool shadows{false};
  bool context_made{false};

  // Frees whatever the constructor got to, also when it threw half-way.
  ~Impl() {
    if (context_made) mjr_freeContext(&context);
    if (model) mj_deleteModel(model);
    if (gl) OSMesaDestroyContext(gl);
  }

  void Render(mjvScene& scene, const RenderView& view, bool segment, cv::Mat* color, cv::Mat* depth_m);
};

Renderer::Renderer(const mjModel* model, int max_width, int max_height, bool shadows)
    : impl_(std::make_unique<Impl>()) {
  InstallMujocoErrorHandlers();
  Impl& r = *impl_;
  r.shadows = shadows;
  r.gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!r.gl) throw MujocoError("osmesa: cannot create an OpenGL context");
  // The window-system buffer is unused (MuJoCo renders into its own
  // framebuffer object) but OSMesa needs one to make the context current.
  r.gl_buffer.resize(64 * 64 * 4);
  if (!OSMesaMakeCurrent(r.gl, r.gl_buffer.data(), GL_UNSIGNED_BYTE, 64, 64))
    throw MujocoError("osmesa: cannot make the OpenGL context current");

  r.model = mj_copyModel(nullptr, model);
  r.model->vis.global.offwidth = std::max(max_width, 64);
  r.model->vis.global.offheight = std::max(max_height, 64);
  r.model->vis.quality.offsamples = 0;
  r.live = std::make_unique<RenderScene>(model);
  mjr_defaultContext(&r.context);
  mjr_makeContext(r.model, &r.context, mjFONTSCALE_100);
  r.context_made = true;
  // Textures from the nearest mip level, bilinear within it, not blended
  // between two (MuJoCo's trilinear GL_LINEAR_MIPMAP_LINEAR): texture
  // sampling is over half of llvmpipe's cost for the textured mine, and
  // this takes a mine frame from 17.1 to 14.2 ms.  The images differ only
  // in bands where the level changes (mean |Δ| 0.0013 at one pose; the
  // floor's spectrum within 9 % in every band: docs/performance.md).
  for (int t = 0; t < r.context.ntexture; ++t) {
    const GLenum target = r.context.textureType[t] == mjTEXTURE_2D ? GL_TEXTURE_2D : GL_TEXTURE_CUBE_MAP;
    glBindTexture(target, r.context.texture[t]);
    glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
  }
  mjr_setBuffer(mjFB_OFFSCREEN, &r.context);
  if (r.context.currentBuffer != mjFB_OFFSCREEN)
    throw MujocoError("mujoco: the offscreen framebuffer is not supported by this OpenGL");
}

Renderer::~Renderer() = default;

RenderView Supersampled(const RenderView& view, int s) {
  RenderView out = view;
  out.f_px = s * view.f_px;
  out.cx = s * (view.cx + 0.5) - 0.5;
  out.cy = s * (view.cy + 0.5) - 0.5;
  out.width = s * view.width;
  out.height = s * view.height;
  return out;
}

void Renderer::Impl::Render(mjvScene& scene, const RenderView& view, bool segment, cv::Mat* color,
                            cv::Mat* depth_m) {
  // Several renderers may live in one thread (tests): make this one's
  // context current before drawing.
  if (OSMesaGetCurrentContext() != gl &&
      !OSMesaMakeCurrent(gl, gl_buffer.data(), GL_UNSIGNED_BYTE, 64, 64))
    throw MujocoError("osmesa: cannot make the OpenGL context current");
  scene.flags[mjRND_SHADOW] = shadows && !segment;
  scene.flags[mjRND_FOG] = 0;
  scene.flags[mjRND_HAZE] = 0;
  scene.flags[mjRND_REFLECTION] = !segment;
  scene.flags[mjRND_SKYBOX] = !segment;
  scene.flags[mjRND_SEGMENT] = segment;
  scene.flags[mjRND_IDCOLOR] = segment;

  // Pose and pinhole frustum (pixel centres at integers, edges at ±0.5).
  const Eigen::Vector3d pos = view.T_W_C.translation();
  const Eigen::Vector3d forward = view.T_W_C.linear().col(2);
  const Eigen::Vector3d up = -view.T_W_C.linear().col(1);
  const double n = view.near_m;
  const double left = n * (-0.5 - view.cx) / view.f_px;
  const double right = n * (view.width - 0.5 - view.cx) / view.f_px;
  for (int c = 0; c < 2; ++c) {
    mjvGLCamera& cam = scene.camera[c];
    for (int i = 0; i < 3; ++i) {
      cam.pos[i] = static_cast<float>(pos[i]);
      cam.forward[i] = static_cast<float>(forward[i]);
      cam.up[i] = static_cast<float>(up[i]);
    }
    cam.frustum_center = static_cast<float>(0.5 * (left + right));
    cam.frustum_top = static_cast<float>(n * (view.cy + 0.5) / view.f_px);
    cam.frustum_bottom = static_cast<float>(-n * (view.height - 0.5 - view.cy) / view.f_px);
    cam.frustum_near = static_cast<float>(n);
    cam.frustum_far = static_cast<float>(view.far_m);
  }
  scene.enabletransform = 0;
  scene.stereo = mjSTEREO_NONE;

  const mjrRect viewport = {0, 0, view.width, view.height};
  mjr_render(viewport, &scene, &context);
  // Read back in the framebuffer's own formats (RGBA8, depth 24 + stencil
  // 8): llvmpipe copies these instead of converting every pixel, as it does
  // for mjr_readPixels' RGB and float depth.  The depth d = z24 / (2²⁴ − 1)
  // is the float mjr_readPixels returns, to the bit.
  const std::size_t pixels = static_cast<std::size_t>(view.width) * view.height;
  rgba.resize(4 * pixels);
  depth_stencil.resize(pixels);
  mjr_setBuffer(mjFB_OFFSCREEN, &context);
  glReadPixels(0, 0, view.width, view.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  glReadPixels(0, 0, view.width, view.height, GL_DEPTH_STENCIL, GL_UNSIGNED_INT_24_8, depth_stencil.data());

  // OpenGL rows are bottom-up: flip while converting.
  const double zn = view.near_m, zf = view.far_m;
  depth_m->create(view.height, view.width, CV_32F);
  for (int y = 0; y < view.height; ++y) {
    const std::uint32_t* src = depth_stencil.data() + static_cast<std::size_t>(view.height - 1 - y) * view.width;
    float* dst = depth_m->ptr<float>(y);
    for (int x = 0; x < view.width; ++x) {
      const float d = static_cast<float>(static_cast<double>(src[x] >> 8) / 16777215.0);
      dst[x] = static_cast<float>(zn / (1.0 - d * (1.0 - zn / zf)));
    }
  }
  const cv::Mat rgba_up(view.height, view.width, CV_8UC4, rgba.data());
  if (!segment) {
    cv::Mat rgb_up;
    cv::cvtColor(rgba_up, rgb_up, cv::COLOR_RGBA2RGB);
    cv::flip(rgb_up, *color, 0);
    return;
  }
  // IDCOLOR: segid + 1 = r + 256·g + 65536·b; segid indexes scene.geoms.
  color->create(view.height, view.width, CV_32S);
  for (int y = 0; y < view.height; ++y) {
    const unsigned char* src = rgba_up.ptr<unsigned char>(view.height - 1 - y);
    int* dst = color->ptr<int>(y);
    for (int x = 0; x < view.width; ++x) {
      const int segid = src[4 * x] + 256 * src[4 * x + 1] + 65536 * src[4 * x + 2] - 1;
      int id = -1;
      if (segid >= 0 && segid < scene.ngeom && scene.geoms[segid].objtype == mjOBJ_GEOM)
        id = scene.geoms[segid].objid;
      dst[x] = id;
    }
  }
}

void Renderer::RenderColor(RenderScene& scene, const RenderView& view, cv::Mat* rgb, cv::Mat* depth_m) {
  impl_->Render(scene.impl_->scene, view, false, rgb, depth_m);
}

void Renderer::RenderGeomIds(RenderScene& scene, const RenderView& view, cv::Mat* geom_id, cv::Mat* depth_m) {
  impl_->Render(scene.impl_->scene, view, true, geom_id, depth_m);
}

void Renderer::RenderColor(const mjModel* model, const mjData* data, const RenderView& view,
                           cv::Mat* rgb, cv::Mat* depth_m) {
  impl_->live->Update(model, data);
  RenderColor(*impl_->live, view, rgb, depth_m);
}

void Renderer::RenderGeomIds(const mjModel* model, const mjData* data, const RenderView& view,
                             cv::Mat* geom_id, cv::Mat* depth_m) {
  impl_->live->Update(model, data);
  RenderGeomIds(*impl_->live, view, geom_id, depth_m);
}

}  // namespace murk::sim
