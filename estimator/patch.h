// Multilevel patches and the photometric error of a landmark (ROVIO's
// direct update), on the image's own intensity units (8-bit visible, raw
// 14-bit thermal counts as float: nothing is rescaled).
//
// Pyramid: level 0 is the image, level l+1 = pyrDown(level l); a pixel u of
// level 0 is u/2^l on level l.  A patch is s×s samples at offsets
// d_j ∈ {−s/2 + ½, …, s/2 − ½} around the landmark's pixel on each level of
// [first_level, last_level], with gradients ∇P_j (central differences)
// taken when the patch was extracted.
//
// At a predicted pixel u, with the patch's affine warp W (2×2, the image
// offset of a patch offset; I when the view has not changed, see
// PatchWarp in estimator/ekf.h), the residual of sample j of level l is
//   e_j = I_l(u/2^l + W·d_j) − (α·P_j + β),
// with the illumination gain α and offset β fitted by least squares, and
//   ∂e_j/∂u = α·W⁻ᵀ·∇P_j / 2^l
// (the template's gradient carried into the image: P(d) = I(u + W·d) gives
// ∇P = Wᵀ·∇I).
// Each row is weighted by the Huber weight √w_j, w_j = min(1, k/|e_j|);
// the columns of ∂e/∂u are made orthogonal to the affine model [P_j, 1]
// (variable projection, so α and β do not absorb the displacement), and a
// Householder QR J = Q·[A; 0] reduces the stack to the 2-D equation
//   A·Δu ≈ −b,  b = (Qᵀe)_{0..1},
// whose noise is σ²·I₂ when each sample's is σ².  What the affine model and
// the displacement leave unexplained estimates that σ² from the patch
// itself (the variance of unit weight of the fit, n samples, 4 parameters):
//   σ̂² = (‖√w·e‖² − ‖b‖²) / (n − 4).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "models/params.h"

namespace murk::estimator {

struct PatchParams {
  int size{6};
  int first_level{1};
  int last_level{2};

  template <class V>
  void Visit(V& v) {
    v("size", size, InRange(2, 32));
    v("first_level", first_level, InRange(0, 5));
    v("last_level", last_level, InRange(0, 5));
  }
};

class ImagePyramid {
 public:
  /// From an 8- or 16-bit single-channel image, levels 0..`levels`-1 as float.
  /// Level 1 is summed from the integers (bit for bit pyrDown of level 0);
  /// with `first_level` ≥ 1 level 0 itself is left empty (nothing reads it).
  ImagePyramid(const cv::Mat& image, int levels, int first_level = 0);
  const cv::Mat& level(int l) const { return levels_[static_cast<std::size_t>(l)]; }
  int levels() const { return static_cast<int>(levels_.size()); }

 private:
  std::vector<cv::Mat> levels_;
};

struct MultilevelPatch {
  std::vector<float> values;             // level-major, row-major s×s per level
  std::vector<Eigen::Vector2f> gradients;
  float contrast{0.0f};                  // mean |P_j − mean P|, intensity units
};

/// The patch around level-0 pixel `uv`; false if it does not fit on every level.
bool ExtractPatch(const ImagePyramid& pyramid, const Eigen::Vector2d& uv, const PatchParams& params,
                  MultilevelPatch* patch);

struct PhotometricLinearization {
  bool valid{false};               // the patch fits in the image and the fit is well posed
  Eigen::Matrix2d A{Eigen::Matrix2d::Zero()};
  Eigen::Vector2d b{Eigen::Vector2d::Zero()};
  double gain{1.0}, offset{0.0};   // α, β
  double mean_abs_residual{0.0};   // after the affine fit, intensity units
  double residual_variance{0.0};   // σ̂², intensity units²
};

/// The reduced photometric equation of `patch` at level-0 pixel `uv`, its
/// samples placed through `warp` (W above); `huber_k` is the Huber threshold
/// in intensity units.
PhotometricLinearization LinearizePatch(const ImagePyramid& pyramid, const MultilevelPatch& patch,
                                        const Eigen::Vector2d& uv, const Eigen::Matrix2d& warp,
                                        const PatchParams& params, double huber_k);

}  // namespace murk::estimator
