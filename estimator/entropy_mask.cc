#include "estimator/entropy_mask.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>
#include <opencv2/core/hal/hal.hpp>
#include <opencv2/imgproc.hpp>

namespace murk::estimator {

cv::Rect RegionEntropy::Region(int c, int r, cv::Size image) const {
  const int x0 = c * image.width / cols, x1 = (c + 1) * image.width / cols;
  const int y0 = r * image.height / rows, y1 = (r + 1) * image.height / rows;
  return {x0, y0, x1 - x0, y1 - y0};
}

double WeightedEntropy(const std::vector<double>& p, const std::vector<double>& omega) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p[i] > 0.0) e -= omega[i] * p[i] * std::log(p[i]);
  return e;
}

std::vector<double> GaussianBinWeights(const EntropyMaskParams& params) {
  std::vector<double> w(params.bins);
  for (int i = 0; i < params.bins; ++i) {
    const double c = (i + 0.5) / params.bins, d = (c - params.weight_mean) / params.weight_sigma;
    w[i] = std::exp(-0.5 * d * d);
  }
  return w;
}

namespace {

// |I ∗ N| at every fourth pixel of every second row, inside the border
// (≈ 38 000 samples of a 640 × 480 frame: the median to about 1 %),
// counted in a histogram of the integer responses; responses above the
// last bin (σ̂ above ≈ 1000 image units, far beyond any camera here) count
// in it, so that σ̂ saturates there.
constexpr int kResponseBins = 4096;

template <class T>
std::int64_t NoiseResponseHistogram(const cv::Mat& image, std::vector<std::int32_t>* hist) {
  std::int64_t n = 0;
  for (int y = 1; y < image.rows - 1; y += 2) {
    const T* a = image.ptr<T>(y - 1);
    const T* b = image.ptr<T>(y);
    const T* c = image.ptr<T>(y + 1);
    for (int x = 1; x < image.cols - 1; x += 4, ++n) {
      const int r = (a[x - 1] + a[x + 1] + c[x - 1] + c[x + 1]) - 2 * (a[x] + b[x - 1] + b[x + 1] + c[x]) + 4 * b[x];
      ++(*hist)[static_cast<std::size_t>(std::min(std::abs(r), kResponseBins - 1))];
    }
  }
  return n;
}

}  // namespace

double NoiseSigma(const cv::Mat& image) {
  CV_Assert(image.type() == CV_8U || image.type() == CV_16U);
  if (image.rows < 3 || image.cols < 3) return 0.0;
  std::vector<std::int32_t> hist(kResponseBins, 0);
  const std::int64_t n = image.type() == CV_8U ? NoiseResponseHistogram<std::uint8_t>(image, &hist)
                                               : NoiseResponseHistogram<std::uint16_t>(image, &hist);
  // The median: the (n/2)-th smallest response, 0-based.
  std::int64_t below = 0;
  int median = 0;
  for (; median < kResponseBins - 1; ++median) {
    below += hist[static_cast<std::size_t>(median)];
    if (below > n / 2) break;
  }
  return median / (0.6745 * 6.0);
}

// Built for AVX2 as well as the x86-64 baseline, picked at load time: the
// row loops vectorise twice as wide, with the same results (no FMA).
#if defined(__x86_64__) && defined(__GNUC__)
#define MURK_ALSO_AVX2 __attribute__((target_clones("avx2", "default")))
#else
#define MURK_ALSO_AVX2
#endif

namespace {

// g of the image rows 1 .. rows − 2 of `padded` (the image with a one-pixel
// border), row by row so that gx and gy stay in cache; returns max g.
template <class T>
MURK_ALSO_AVX2 float GradientRows(const cv::Mat& padded, cv::Mat* g) {
  const int cols = g->cols;
  std::vector<float> gx(cols), gy(cols), column_max(cols, 0.0f);
  for (int y = 0; y < g->rows; ++y) {
    const T* a = padded.ptr<T>(y);  // image rows y − 1, y, y + 1; image column x at x + 1
    const T* b = padded.ptr<T>(y + 1);
    const T* c = padded.ptr<T>(y + 2);
    float* dx = gx.data();
    float* dy = gy.data();
    for (int x = 0; x < cols; ++x) {
      dx[x] = (3 * (a[x + 2] - a[x] + c[x + 2] - c[x]) + 10 * (b[x + 2] - b[x])) * (1.0f / 32);
      dy[x] = (3 * (c[x] - a[x] + c[x + 2] - a[x + 2]) + 10 * (c[x + 1] - a[x + 1])) * (1.0f / 32);
    }
    float* row = g->ptr<float>(y);
    cv::hal::magnitude32f(dx, dy, row, cols);
    cv::hal::max32f(row, 0, column_max.data(), 0, column_max.data(), 0, cols, 1, nullptr);
  }
  float top = 0.0f;
  for (float m : column_max) top = std::max(top, m);
  return top;
}

}  // namespace

cv::Mat GradientMagnitude(const cv::Mat& image, double* g_top) {
  CV_Assert(image.type() == CV_8U || image.type() == CV_16U);
  // The Scharr sums in integers are cv::Scharr's float values exactly: each
  // of its partial sums is a multiple of 1/32 well inside float's 24 bits.
  cv::Mat padded, g(image.size(), CV_32F);
  cv::copyMakeBorder(image, padded, 1, 1, 1, 1, cv::BORDER_REFLECT_101);
  const float top = image.type() == CV_8U ? GradientRows<std::uint8_t>(padded, &g)
                                          : GradientRows<std::uint16_t>(padded, &g);
  if (g_top != nullptr) *g_top = top;
  return g;
}

MURK_ALSO_AVX2 RegionEntropy ComputeRegionEntropy(const cv::Mat& image, const EntropyMaskParams& params) {
  CV_Assert(image.type() == CV_8U || image.type() == CV_16U);
  double g_top = 0.0;
  const cv::Mat g = GradientMagnitude(image, &g_top);
  const int cols = g.cols;
  // Histograms count in kLanes interleaved copies (pixel x in copy x mod
  // kLanes): a `+= 1` into the few busy bins is otherwise a chain of
  // dependent stores.  Where the pixels of a row count is computed first,
  // in a loop of its own, so that it vectorises.
  constexpr int kLanes = 4;
  std::vector<int> index(cols);

  // Histogram range: the 99th percentile of g (from a coarse histogram), floored.
  double g_max = params.gradient_floor;
  if (g_top > 0.0) {
    constexpr int kCoarse = 1024;
    std::vector<int> coarse(kLanes * (kCoarse + 1), 0);
    const float scale = static_cast<float>(kCoarse / g_top);
    for (int y = 0; y < g.rows; ++y) {
      const float* row = g.ptr<float>(y);
      int* at = index.data();
      for (int x = 0; x < cols; ++x) at[x] = (x & (kLanes - 1)) * (kCoarse + 1) + static_cast<int>(row[x] * scale);
      for (int x = 0; x < cols; ++x) ++coarse[at[x]];
    }
    for (int lane = 1; lane < kLanes; ++lane)
      for (int i = 0; i <= kCoarse; ++i) coarse[i] += coarse[lane * (kCoarse + 1) + i];
    const std::int64_t target = static_cast<std::int64_t>(0.99 * static_cast<double>(g.total()));
    std::int64_t acc = 0;
    int i = 0;
    for (; i <= kCoarse; ++i) {
      acc += coarse[i];
      if (acc >= target) break;
    }
    g_max = std::max(g_max, (i + 1) * g_top / kCoarse);
  }

  RegionEntropy out;
  out.cols = params.grid_cols;
  out.rows = params.grid_rows;
  out.gradient_max = g_max;
  out.noise_sigma = params.noise_sigmas > 0.0 ? NoiseSigma(image) : 0.0;
  const int n = out.cols * out.rows;
  out.entropy.assign(n, 0.0);
  out.candidate.assign(n, false);
  const int bins = params.bins, last = bins - 1;
  const float to_bin = static_cast<float>(bins / g_max);
  const float noise = static_cast<float>(params.noise_sigmas * out.noise_sigma);
  // Region (c, r) counts at counts[((r·cols + c)·kLanes + lane)·bins + bin];
  // within a region row, pixel column x at column_offset[x] + its bin.
  std::vector<int> counts(static_cast<std::size_t>(n * kLanes * bins), 0), column_offset(cols);
  for (int c = 0; c < out.cols; ++c) {
    const cv::Rect rect = out.Region(c, 0, image.size());
    for (int x = rect.x; x < rect.x + rect.width; ++x) column_offset[x] = (c * kLanes + (x & (kLanes - 1))) * bins;
  }
  for (int r = 0; r < out.rows; ++r) {
    const cv::Rect band = out.Region(0, r, image.size());
    int* band_counts = counts.data() + r * out.cols * kLanes * bins;
    for (int y = band.y; y < band.y + band.height; ++y) {
      const float* row = g.ptr<float>(y);
      const int* offset = column_offset.data();
      int* at = index.data();
      for (int x = 0; x < cols; ++x) {
        const float structure = row[x] < noise ? 0.0f : row[x];  // below the noise floor: bin 0
        at[x] = offset[x] + std::min(last, static_cast<int>(structure * to_bin));
      }
      for (int x = 0; x < cols; ++x) ++band_counts[at[x]];
    }
  }
  const std::vector<double> omega = GaussianBinWeights(params);
  std::vector<double> hist(bins);
  for (int i = 0; i < n; ++i) {
    const cv::Rect rect = out.Region(i % out.cols, i / out.cols, image.size());
    for (int k = 0; k < bins; ++k) {
      int total = 0;
      for (int lane = 0; lane < kLanes; ++lane) total += counts[static_cast<std::size_t>((i * kLanes + lane) * bins + k)];
      hist[static_cast<std::size_t>(k)] = total / static_cast<double>(rect.area());
    }
    out.entropy[i] = WeightedEntropy(hist, omega);
  }
  double sum = 0.0;
  for (double e : out.entropy) sum += e;
  out.mean = sum / n;
  for (int i = 0; i < n; ++i)
    out.candidate[i] = out.entropy[i] > out.mean && out.entropy[i] > params.min_entropy;
  return out;
}

int EntropyMask::usable_count() const { return static_cast<int>(std::count(usable.begin(), usable.end(), true)); }
int EntropyMask::rejected_count() const {
  return static_cast<int>(std::count(rejected.begin(), rejected.end(), true));
}
int EntropyMask::candidate_count() const {
  return static_cast<int>(std::count(spatial.candidate.begin(), spatial.candidate.end(), true));
}

cv::Mat EntropyMask::PixelMask(cv::Size image) const {
  if (!enabled) return cv::Mat(image, CV_8U, cv::Scalar(255));
  cv::Mat m = cv::Mat::zeros(image, CV_8U);
  for (int r = 0; r < spatial.rows; ++r)
    for (int c = 0; c < spatial.cols; ++c)
      if (usable[r * spatial.cols + c]) m(spatial.Region(c, r, image)).setTo(255);
  return m;
}

EntropyMask EntropyMaskTracker::Update(const cv::Mat& image) {
  EntropyMask mask;
  mask.enabled = enabled_;
  mask.spatial = ComputeRegionEntropy(image, params_);
  history_.push_back(mask.spatial.candidate);
  while (static_cast<int>(history_.size()) > params_.window_frames) history_.pop_front();
  const std::size_t n = mask.spatial.candidate.size();
  mask.usable.assign(n, false);
  mask.rejected.assign(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    int hits = 0;
    for (const auto& h : history_) hits += h[i];
    mask.usable[i] = mask.spatial.candidate[i] && hits >= params_.min_candidate_frames;
    mask.rejected[i] = mask.spatial.candidate[i] && !mask.usable[i];
  }
  return mask;
}

}  // namespace murk::estimator
