// The paper's landmark-selection mask (Khattak et al. 2019, Eq. 2, Fig. 5):
// image regions whose Gaussian-weighted spatial entropy of the gradient
// image is above the mean over all regions, and stays so over a temporal
// window.  A pure per-frame computation plus a small temporal state per camera.
//
// Per frame, on the image's own bit depth (8-bit visible, 14-bit thermal):
//   g(u, v)   = ‖∇I‖ (Scharr)
//   g_max     = max(q99(g), gradient_floor)    the histogram's range, so that
//                                              a scaled copy of a scene bins alike
//   p_r(i)    = share of region r's pixels with g in bin i of N over [0, g_max]
//               (g below noise_sigmas·σ̂ counts in bin 0:
//               sensor noise is not structure)
//   σ̂        = median |I ∗ N| / (0.6745·‖N‖₂),  N = [1 −2 1; −2 4 −2; 1 −2 1],
//               ‖N‖₂ = 6: the frame's noise σ (Immerkær's operator, which
//               cancels structure up to second order, with a median instead
//               of his mean so that edges and speckles do not raise it)
//   ω(i)      = exp(−(c_i − μ)² / (2σ²)),  c_i = (i + ½)/N
//   e_r       = −Σ_i ω(i)·p_r(i)·log p_r(i)
//   candidate = e_r > mean_r(e) and e_r > min_entropy
// Temporal: region r is usable when it is a candidate now and was one in at
// least k of the camera's last n frames (this one included); a candidate
// that is not usable is "rejected" (the paper's red boxes).
#pragma once

#include <cstdint>
#include <deque>
#include <opencv2/core.hpp>
#include <vector>

#include "models/params.h"

namespace murk::estimator {

struct EntropyMaskParams {
  int grid_cols{8};            // regions across (the paper's R×R grid, R configurable per axis)
  int grid_rows{8};
  int bins{16};                // histogram bins of the gradient magnitude
  double weight_mean{0.35};    // μ of ω, in [0, 1] of the histogram range
  double weight_sigma{0.3};    // σ of ω
  double min_entropy{0.05};    // absolute floor: a black or flat frame has no candidates
  double gradient_floor{20.0}; // smallest g_max, in the image's intensity units
  double noise_sigmas{2.0};    // gradients below this many σ̂ (the frame's own noise) count as no structure: bin 0
  int window_frames{5};        // n
  int min_candidate_frames{4}; // k

  template <class V>
  void Visit(V& v) {
    v("grid_cols", grid_cols, InRange(1, 64));
    v("grid_rows", grid_rows, InRange(1, 64));
    v("bins", bins, InRange(2, 256));
    v("weight_mean", weight_mean, InRange(0.0, 1.0));
    v("weight_sigma", weight_sigma, InRange(0.01, 10.0));
    v("min_entropy", min_entropy, NonNegative());
    v("gradient_floor", gradient_floor, Positive());
    v("noise_sigmas", noise_sigmas, NonNegative());
    v("window_frames", window_frames, InRange(1, 100));
    v("min_candidate_frames", min_candidate_frames, InRange(1, 100));
  }
};

/// `estimator.entropy_mask`: on or off (off: candidates from the whole
/// image, the paper's baseline), and each camera's parameters.
struct EntropyMaskConfig {
  bool enabled{true};
  EntropyMaskParams visible{8, 8, 16, 0.35, 0.3, 0.05, 20.0, 2.0, 5, 4};  // 8-bit DN
  EntropyMaskParams thermal{8, 8, 16, 0.35, 0.3, 0.05, 30.0, 2.0, 5, 4};  // 14-bit counts

  template <class V>
  void Visit(V& v) {
    v("enabled", enabled);
    v("visible", visible);
    v("thermal", thermal);
  }
};

/// The spatial part of one frame: region entropies and candidates, row-major.
struct RegionEntropy {
  int cols{0}, rows{0};
  std::vector<double> entropy;
  std::vector<bool> candidate;
  double mean{0.0};
  double gradient_max{0.0};  // g_max of the histograms
  double noise_sigma{0.0};   // σ̂ of the frame (0 unless noise_sigmas > 0)

  /// Pixel rectangle of region (c, r) in an image of the given size.
  cv::Rect Region(int c, int r, cv::Size image) const;
};

/// The weighted entropy of one histogram p (Σ p = 1) under weights ω.
double WeightedEntropy(const std::vector<double>& p, const std::vector<double>& omega);

/// The Gaussian weights ω(i) for `params.bins` bins.
std::vector<double> GaussianBinWeights(const EntropyMaskParams& params);

/// g = ‖∇I‖ of a CV_8U or CV_16U image (Scharr, normalised: a unit step
/// gives ≈ 1), CV_32F in the image's own units: bit for bit cv::Scharr
/// (reflect-101 border, scale 1/32) of x and of y, then cv::magnitude.
/// `g_top`, if not null, receives max g.
cv::Mat GradientMagnitude(const cv::Mat& image, double* g_top = nullptr);

/// The noise σ̂ of a CV_8U or CV_16U image, in its own units (above).
double NoiseSigma(const cv::Mat& image);

/// The spatial entropy of every region of a CV_8U or CV_16U image.
RegionEntropy ComputeRegionEntropy(const cv::Mat& image, const EntropyMaskParams& params);

/// A frame's mask after the temporal window.
struct EntropyMask {
  RegionEntropy spatial;
  std::vector<bool> usable;    // candidate now and in ≥ k of the last n frames
  std::vector<bool> rejected;  // candidate now, not usable
  int usable_count() const;
  int rejected_count() const;
  int candidate_count() const;
  /// CV_8U, 255 where features may be taken (all 255 when the mask is off).
  cv::Mat PixelMask(cv::Size image) const;
  bool enabled{true};
};

/// The temporal window of one camera.
class EntropyMaskTracker {
 public:
  /// `enabled` false: every region is usable (the baseline), the entropies
  /// are still computed and reported.
  EntropyMaskTracker(const EntropyMaskParams& params, bool enabled)
      : params_(params), enabled_(enabled) {}

  /// Computes this frame's mask and advances the window.
  EntropyMask Update(const cv::Mat& image);

 private:
  EntropyMaskParams params_;
  bool enabled_;
  std::deque<std::vector<bool>> history_;  // the last n candidate sets, newest last
};

}  // namespace murk::estimator
