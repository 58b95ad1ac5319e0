#include "sim/image_motion.h"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace murk::sim {
namespace {

// Taps at most half a pixel apart along the flow, a power of two of them,
// at most 16.
constexpr int kMaxTaps = 16;
constexpr double kTapSpacingPx = 0.5;
// The bolometer's exponential tail is smooth: a pixel between its taps.
constexpr double kBolometerTapSpacingPx = 1.0;

int TapCount(double length_px, double spacing_px) {
  int n = 1;
  while (n < kMaxTaps && n * spacing_px < length_px) n *= 2;
  return n;
}

double MaxFlow(const cv::Mat& flow) {
  float max2 = 0.0f;
  for (int r = 0; r < flow.rows; ++r) {
    const float* f = flow.ptr<float>(r);
    for (int i = 0; i < 2 * flow.cols; i += 2) max2 = std::max(max2, f[i] * f[i] + f[i + 1] * f[i + 1]);
  }
  return std::sqrt(static_cast<double>(max2));
}

// out(u) = base(u) + w·image(u + s·u̇) (base empty: 0), image bilinear with
// its edges replicated (the sample point clamped into the image): a remap
// and the sum in one pass, on rows in parallel (cv::remap would need a map
// of absolute coordinates made first and a pass after it to add).
cv::Mat AddShifted(const cv::Mat& base, const cv::Mat& image, const cv::Mat& flow, double s, double w) {
  CV_Assert(image.type() == CV_32F && image.cols >= 2 && image.rows >= 2 && flow.type() == CV_32FC2 &&
            flow.size() == image.size() && (base.empty() || base.size() == image.size()));
  cv::Mat out(image.size(), CV_32F);
  const int W = image.cols, H = image.rows;
  const float sf = static_cast<float>(s), wf = static_cast<float>(w);
  const float u_max = static_cast<float>(W - 1), v_max = static_cast<float>(H - 1);
  const std::size_t stride = image.step1();
  const float* img = image.ptr<float>(0);
  cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const float* f = flow.ptr<float>(v);
      const float* b = base.empty() ? nullptr : base.ptr<float>(v);
      float* o = out.ptr<float>(v);
      for (int u = 0; u < W; ++u) {
        const float x = std::clamp(static_cast<float>(u) + sf * f[2 * u], 0.0f, u_max);
        const float y = std::clamp(static_cast<float>(v) + sf * f[2 * u + 1], 0.0f, v_max);
        const int x0 = std::min(static_cast<int>(x), W - 2), y0 = std::min(static_cast<int>(y), H - 2);
        const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
        const float* p0 = img + static_cast<std::size_t>(y0) * stride + x0;
        const float* p1 = p0 + stride;
        const float top = p0[0] + ax * (p0[1] - p0[0]), bottom = p1[0] + ax * (p1[1] - p1[0]);
        const float value = wf * (top + ay * (bottom - top));
        o[u] = b ? b[u] + value : value;
      }
    }
  });
  return out;
}

// w·Σ_{k<n} r^k·image(u + (s0 + k·Δ)·u̇) for n a power of two, by doubling:
//   E_1 = w·image(u + s0·u̇),  E_2m(u) = E_m(u) + r^m·E_m(u + m·Δ·u̇),
// 1 + log₂n passes instead of n (the flow taken as locally constant over
// the smear, as the taps take it).
cv::Mat GeometricSmear(const cv::Mat& image, const cv::Mat& flow, double s0, double delta, int n, double r, double w) {
  cv::Mat e = s0 == 0.0 ? cv::Mat(image * w) : AddShifted(cv::Mat(), image, flow, s0, w);
  double rm = r;
  for (int m = 1; m < n; m *= 2, rm *= rm) e = AddShifted(e, e, flow, m * delta, rm);
  return e;
}

}  // namespace

cv::Mat OpticalFlow(const cv::Mat& depth_m, const CameraIntrinsics& k, const CameraTwist& t) {
  cv::Mat flow(depth_m.size(), CV_32FC2);
  const float vx = static_cast<float>(t.v_C.x()), vy = static_cast<float>(t.v_C.y()), vz = static_cast<float>(t.v_C.z());
  const float wx = static_cast<float>(t.omega_C.x()), wy = static_cast<float>(t.omega_C.y()),
              wz = static_cast<float>(t.omega_C.z());
  const float fx = static_cast<float>(k.fx), fy = static_cast<float>(k.fy);
  std::vector<float> x_of_column(static_cast<std::size_t>(depth_m.cols));
  for (int c = 0; c < depth_m.cols; ++c) x_of_column[static_cast<std::size_t>(c)] = static_cast<float>((c - k.cx) / k.fx);
  constexpr float kInfinity = std::numeric_limits<float>::infinity();
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* z_row = depth_m.ptr<float>(r);
    float* out = flow.ptr<float>(r);
    const float y = static_cast<float>((r - k.cy) / k.fy);
    for (int c = 0; c < depth_m.cols; ++c) {
      const float x = x_of_column[static_cast<std::size_t>(c)];
      const float z = z_row[c];
      const float inv_z = z > 0.0f && z < kInfinity ? 1.0f / z : 0.0f;  // false for NaN too
      const float du = (-vx + x * vz) * inv_z + x * y * wx - (1.0f + x * x) * wy + y * wz;
      const float dv = (-vy + y * vz) * inv_z + (1.0f + y * y) * wx - x * y * wy - x * wz;
      out[2 * c] = fx * du;
      out[2 * c + 1] = fy * dv;
    }
  }
  return flow;
}

cv::Mat ExposureBlur(const cv::Mat& J, const cv::Mat& flow, double exposure_s, double tap_spacing_px) {
  const double length_px = MaxFlow(flow) * exposure_s;
  if (!(exposure_s > 0.0) || length_px < 0.1) return J;
  // Midpoints of n equal parts of [−T/2, T/2], equally weighted.
  const int n = TapCount(length_px, tap_spacing_px);
  const double delta = exposure_s / n;
  return GeometricSmear(J, flow, -0.5 * exposure_s + 0.5 * delta, delta, n, 1.0, 1.0 / n);
}

cv::Mat Bolometer::Respond(const cv::Mat& L, const cv::Mat& flow, double t_s) {
  if (!(tau_s_ > 0.0)) return L;
  if (y_.empty() || y_.size() != L.size() || !(t_s > t_s_)) {
    y_ = L.clone();
    t_s_ = t_s;
    return L;  // not y_ itself: the caller draws dust into what it gets
  }
  const double dt = t_s - t_s_;
  t_s_ = t_s;
  // The recent past, [0, S] with S = min(Δt, 4τ) (98 % of the weight):
  // segments of a pixel along the flow (a power of two, at most 16), each
  // weighted by the kernel's integral over it and sampled at its midpoint;
  // past S the image now stands in for the rest of the interval, and the
  // frame before for what is older.
  const double span = std::min(dt, 4.0 * tau_s_);
  const double length_px = MaxFlow(flow) * span;
  const int n = length_px < 0.05 ? 1 : TapCount(length_px, kBolometerTapSpacingPx);
  // n equal segments of [0, S]: weights (1 − e^(−Δ/τ))·e^(−kΔ/τ), geometric.
  const double delta = span / n;
  const double w0 = 1.0 - std::exp(-delta / tau_s_);
  // Between S and Δt (a weight under e⁻⁴) the current image stands in.
  double gap = std::exp(-span / tau_s_) - std::exp(-dt / tau_s_);
  cv::Mat recent;
  if (length_px < 0.05) gap += 1.0 - std::exp(-span / tau_s_);  // still: all of [0, Δt] is the image now
  else recent = GeometricSmear(L, flow, 0.5 * delta, delta, n, std::exp(-delta / tau_s_), w0);
  // y = recent + gap·L + e^(−Δt/τ)·y, in one pass.
  const float g = static_cast<float>(gap), decay = static_cast<float>(std::exp(-dt / tau_s_));
  for (int v = 0; v < L.rows; ++v) {
    const float* l = L.ptr<float>(v);
    const float* rec = recent.empty() ? nullptr : recent.ptr<float>(v);
    float* y = y_.ptr<float>(v);
    for (int u = 0; u < L.cols; ++u) y[u] = (rec ? rec[u] : 0.0f) + g * l[u] + decay * y[u];
  }
  return y_.clone();
}

}  // namespace murk::sim
