// Fog and dust seen by a camera: the fog's optical length per pixel and the
// dust particles drawn into the image.  Shared by both cameras.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

#include "models/camera_rig.h"
#include "sim/camera_geometry.h"
#include "sim/obscurants.h"

namespace murk::sim {

/// Bilinear upsampling of values sampled every `step` pixels (grid point
/// (i, j) at pixel (i·step, j·step)) to an image of `size`.
cv::Mat UpsampleGrid(const cv::Mat& coarse, int step, cv::Size size);

/// τ/β per output pixel (CV_32F, m): the density-weighted length of each
/// pixel's ray up to the surface (range = Z·ray_scale), evaluated on a grid
/// every `step` pixels and interpolated (the density texture is smooth).
cv::Mat FogOpticalLength(const FogField& fog, const CameraGeometry& geometry,
                         const Eigen::Isometry3d& T_W_C, const cv::Mat& depth_m, double t_s,
                         int step = 8);

/// The pixels a SplatDust call changed and each one's value before it: the
/// dust-free image where it differs, so that a dust label needs no copy of
/// the whole image.  One per camera, reused frame to frame (Reset costs the
/// pixels touched, not the image).
class DustTouches {
 public:
  struct Pixel {
    int index;    // row-major, into a continuous image
    float clean;  // its value before the first grain
  };

  /// Forgets the last frame's pixels, for an image of `pixels` pixels.
  void Reset(int pixels) {
    for (const Pixel& p : pixels_) seen_[p.index] = 0;
    pixels_.clear();
    if (seen_.size() != static_cast<std::size_t>(pixels)) seen_.assign(pixels, 0);
  }
  /// Records pixel `index`, of value `value`, unless it already is.
  void Touch(int index, float value) {
    if (seen_[index]) return;
    seen_[index] = 1;
    pixels_.push_back({index, value});
  }
  const std::vector<Pixel>& pixels() const { return pixels_; }

 private:
  std::vector<Pixel> pixels_;
  std::vector<unsigned char> seen_;
};

/// Splats dust grains of radius a into a linear image J (in place).  A
/// grain at depth Z is a disc of radius f·a/Z; through a lens (null: a
/// pinhole) it is spread over the blur disc b(Z) (models/camera_rig.h,
/// LensParams), so its image is a disc of radius R = √((f·a/Z)² + (b/2)²)
/// holding the grain's area: each of its n pixels (n = 1 when R < ½) gets
/// the weight w = α·min(1, π(f·a/Z)²/n).
/// Pixels where the scene is nearer than the grain are left alone.
/// `particle(p_W, u, v)` gives its radiance L_p and opacity α; a covered
/// pixel becomes
///   J ← J·(1 − w) + (L_p·t + J·(1 − t))·w
/// with t the fog transmission between the camera and the particle.
/// `touched` (null: not recorded; J continuous otherwise) gets each covered
/// pixel with its value before the splat; call its Reset first.
template <class ParticleFn>
void SplatDust(const std::vector<DustParticle>& grains, double grain_radius_m, const CameraGeometry& geometry,
               const Eigen::Isometry3d& T_W_C, const cv::Mat& depth_m,
               const cv::Mat* transmission, const LensParams* lens, ParticleFn particle, cv::Mat* J,
               DustTouches* touched = nullptr) {
  assert(!touched || J->isContinuous());
  const Eigen::Isometry3d T_C_W = T_W_C.inverse();
  const CameraIntrinsics& k = geometry.model().intrinsics();
  const double f = 0.5 * (k.fx + k.fy);
  for (const DustParticle& d : grains) {
    const Eigen::Vector3d p_C = T_C_W * d.p_W;
    if (p_C.z() < 0.05) continue;
    Eigen::Vector2d uv;
    if (!geometry.model().Project(p_C, &uv)) continue;
    const int cu = std::clamp(static_cast<int>(std::lround(uv.x())), 0, depth_m.cols - 1);
    const int cv_ = std::clamp(static_cast<int>(std::lround(uv.y())), 0, depth_m.rows - 1);
    if (depth_m.at<float>(cv_, cu) < p_C.z()) continue;  // behind the scene
    const auto [value, alpha] = particle(d.p_W, cu, cv_);
    const double r_px = f * grain_radius_m / p_C.z();
    const double half_blur = lens ? 0.5 * lens->BlurDiameterPx(f, p_C.z()) : 0.0;
    const double R = std::sqrt(r_px * r_px + half_blur * half_blur);
    const int reach = R < 0.5 ? 0 : static_cast<int>(std::ceil(R - 0.5));
    const double R2 = R * R + 0.25;
    int n = 0;
    for (int dv = -reach; dv <= reach; ++dv)
      for (int du = -reach; du <= reach; ++du) n += (du * du + dv * dv <= R2);
    const float cover = static_cast<float>(std::min(1.0, M_PI * r_px * r_px / n));
    const float w = cover * static_cast<float>(alpha);
    for (int dv = -reach; dv <= reach; ++dv)
      for (int du = -reach; du <= reach; ++du) {
        const int u = cu + du, v = cv_ + dv;
        if (u < 0 || v < 0 || u >= J->cols || v >= J->rows || du * du + dv * dv > R2) continue;
        const float surface_z = depth_m.at<float>(v, u);
        if (surface_z < p_C.z()) continue;
        // Fog between camera and particle: the surface's transmission scaled
        // to the particle's distance.
        float t = 1.0f;
        if (transmission)
          t = std::pow(std::max(transmission->at<float>(v, u), 1e-6f),
                       static_cast<float>(p_C.z() / std::max(1e-3f, surface_z)));
        float& pixel = J->at<float>(v, u);
        if (touched) touched->Touch(v * J->cols + u, pixel);
        const float seen = static_cast<float>(value) * t + pixel * (1.0f - t);
        pixel = pixel * (1.0f - w) + seen * w;
      }
  }
}

}  // namespace murk::sim
