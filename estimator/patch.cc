#include "estimator/patch.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace murk::estimator {
namespace {

// Bilinear sample of a float image; false outside [0, w−1]×[0, h−1].
bool Sample(const cv::Mat& img, double x, double y, float* value) {
  if (!(x >= 0.0 && y >= 0.0 && x <= img.cols - 1.0 && y <= img.rows - 1.0)) return false;
  const int x0 = std::min(static_cast<int>(x), img.cols - 2), y0 = std::min(static_cast<int>(y), img.rows - 2);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y0 + 1);
  *value = (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
  return true;
}

double Offset(int j, int size) { return j - 0.5 * size + 0.5; }

// OpenCV's default border (reflect-101) for index i of [0, n), n ≥ 2.
int Reflect101(int i, int n) {
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * n - 2 - i;
  return i;
}

// Built for AVX2 as well as the x86-64 baseline, picked at load time (the
// integer sums are the same either way).
#if defined(__x86_64__) && defined(__GNUC__)
#define MURK_ALSO_AVX2 __attribute__((target_clones("avx2", "default")))
#else
#define MURK_ALSO_AVX2
#endif

// cv::pyrDown of the float copy of an 8- or 16-bit image, from the integers
// and without that copy.  The kernel k = [1 4 6 4 1]ᵀ·[1 4 6 4 1]/256
// weighs a pixel by at most 256·65535 < 2^24 before the final /256, so every
// partial sum OpenCV forms in float is an exact integer, whatever its order:
// the integer sum times 1/256 is its result bit for bit.  Per output row:
// the vertical sum of its five image rows (reflect-101), then the
// horizontal one of that row.
template <class T>
MURK_ALSO_AVX2 cv::Mat PyrDownOfIntegers(const cv::Mat& image) {
  const int w = image.cols, h = image.rows, dw = (w + 1) / 2, dh = (h + 1) / 2;
  cv::Mat out(dh, dw, CV_32F);
  std::vector<std::int32_t> column_sums(static_cast<std::size_t>(w));
  std::int32_t* v = column_sums.data();
  const int inner_end = (w - 1) / 2;  // 1 ≤ x < inner_end: all of 2x − 2 … 2x + 2 inside (w ≥ 3)
  for (int y = 0; y < dh; ++y) {
    const T* a = image.ptr<T>(Reflect101(2 * y - 2, h));
    const T* b = image.ptr<T>(Reflect101(2 * y - 1, h));
    const T* c = image.ptr<T>(Reflect101(2 * y, h));
    const T* d = image.ptr<T>(Reflect101(2 * y + 1, h));
    const T* e = image.ptr<T>(Reflect101(2 * y + 2, h));
    for (int x = 0; x < w; ++x) v[x] = a[x] + e[x] + 4 * (b[x] + d[x]) + 6 * c[x];
    float* o = out.ptr<float>(y);
    auto reflected = [&](int x) {
      return v[Reflect101(2 * x - 2, w)] + v[Reflect101(2 * x + 2, w)] +
             4 * (v[Reflect101(2 * x - 1, w)] + v[Reflect101(2 * x + 1, w)]) + 6 * v[Reflect101(2 * x, w)];
    };
    constexpr float kScale = 1.0f / 256.0f;
    o[0] = static_cast<float>(reflected(0)) * kScale;
    for (int x = 1; x < inner_end; ++x)
      o[x] = static_cast<float>(v[2 * x - 2] + v[2 * x + 2] + 4 * (v[2 * x - 1] + v[2 * x + 1]) + 6 * v[2 * x]) * kScale;
    for (int x = std::max(1, inner_end); x < dw; ++x) o[x] = static_cast<float>(reflected(x)) * kScale;
  }
  return out;
}

}  // namespace

ImagePyramid::ImagePyramid(const cv::Mat& image, int levels, int first_level) {
  levels_.resize(static_cast<std::size_t>(std::max(levels, 1)));
  const bool integers = (image.type() == CV_8U || image.type() == CV_16U) && image.cols >= 3 && image.rows >= 3;
  if (first_level <= 0 || levels < 2 || !integers) image.convertTo(levels_[0], CV_32F);
  if (levels >= 2)
    levels_[1] = !integers ? [&] { cv::Mat down; cv::pyrDown(levels_[0], down); return down; }()
                 : image.type() == CV_8U ? PyrDownOfIntegers<std::uint8_t>(image)
                                         : PyrDownOfIntegers<std::uint16_t>(image);
  for (std::size_t l = 2; l < levels_.size(); ++l) cv::pyrDown(levels_[l - 1], levels_[l]);
}

bool ExtractPatch(const ImagePyramid& pyramid, const Eigen::Vector2d& uv, const PatchParams& p,
                  MultilevelPatch* patch) {
  const int s = p.size;
  patch->values.clear();
  patch->gradients.clear();
  for (int l = p.first_level; l <= p.last_level; ++l) {
    if (l >= pyramid.levels()) return false;
    const cv::Mat& img = pyramid.level(l);
    const double scale = std::ldexp(1.0, -l);
    const double cx = uv.x() * scale, cy = uv.y() * scale;
    // An (s+2)² sample so that every patch sample has central differences.
    std::vector<float> ext(static_cast<std::size_t>((s + 2) * (s + 2)));
    for (int r = -1; r <= s; ++r)
      for (int c = -1; c <= s; ++c)
        if (!Sample(img, cx + Offset(c, s), cy + Offset(r, s), &ext[static_cast<std::size_t>((r + 1) * (s + 2) + c + 1)]))
          return false;
    auto at = [&](int r, int c) { return ext[static_cast<std::size_t>((r + 1) * (s + 2) + c + 1)]; };
    for (int r = 0; r < s; ++r)
      for (int c = 0; c < s; ++c) {
        patch->values.push_back(at(r, c));
        patch->gradients.emplace_back(0.5f * (at(r, c + 1) - at(r, c - 1)), 0.5f * (at(r + 1, c) - at(r - 1, c)));
      }
  }
  float mean = 0.0f, deviation = 0.0f;
  for (float v : patch->values) mean += v;
  mean /= static_cast<float>(patch->values.size());
  for (float v : patch->values) deviation += std::abs(v - mean);
  patch->contrast = deviation / static_cast<float>(patch->values.size());
  return true;
}

PhotometricLinearization LinearizePatch(const ImagePyramid& pyramid, const MultilevelPatch& patch,
                                        const Eigen::Vector2d& uv, const Eigen::Matrix2d& warp,
                                        const PatchParams& p, double huber_k) {
  PhotometricLinearization out;
  const int s = p.size;
  const int n = static_cast<int>(patch.values.size());
  if (n == 0 || !(std::abs(warp.determinant()) > 1e-6)) return out;
  const Eigen::Matrix2d to_image_gradient = warp.inverse().transpose();
  Eigen::VectorXd I(n), P(n), scale(n);
  Eigen::MatrixXd G(n, 2);
  int j = 0;
  for (int l = p.first_level; l <= p.last_level; ++l) {
    if (l >= pyramid.levels()) return out;
    const cv::Mat& img = pyramid.level(l);
    const double sc = std::ldexp(1.0, -l);
    for (int r = 0; r < s; ++r)
      for (int c = 0; c < s; ++c, ++j) {
        const Eigen::Vector2d at = uv * sc + warp * Eigen::Vector2d(Offset(c, s), Offset(r, s));
        float v;
        if (!Sample(img, at.x(), at.y(), &v)) return out;
        I(j) = v;
        P(j) = patch.values[static_cast<std::size_t>(j)];
        G.row(j) = sc * (to_image_gradient * patch.gradients[static_cast<std::size_t>(j)].cast<double>()).transpose();
      }
  }
  // Affine illumination fit I ≈ α·P + β (on centred P, so that it is well
  // conditioned at any intensity scale), then Huber weights on its residual
  // and a weighted refit.
  const double mean_P = P.mean();
  Eigen::MatrixXd M(n, 2);
  M.col(0) = P.array() - mean_P;
  M.col(1).setOnes();
  if (M.col(0).squaredNorm() < 1e-6 * n) return out;  // a flat patch: no gain, no position
  Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  Eigen::Vector2d ab(1.0, 0.0);
  Eigen::VectorXd e(n);
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::MatrixXd Mw = w.cwiseSqrt().asDiagonal() * M;
    ab = (Mw.transpose() * Mw).ldlt().solve(Mw.transpose() * (w.cwiseSqrt().asDiagonal() * I));
    e = I - M * ab;
    for (int i = 0; i < n; ++i) w(i) = std::abs(e(i)) <= huber_k ? 1.0 : huber_k / std::abs(e(i));
  }
  const Eigen::VectorXd sw = w.cwiseSqrt();
  const Eigen::MatrixXd Mw = sw.asDiagonal() * M;
  Eigen::MatrixXd J = sw.asDiagonal() * (ab(0) * G);
  const Eigen::VectorXd ew = sw.asDiagonal() * e;
  // Variable projection: remove the affine model's span from ∂e/∂u.
  const Eigen::HouseholderQR<Eigen::MatrixXd> qm(Mw);
  const Eigen::MatrixXd Qm = qm.householderQ() * Eigen::MatrixXd::Identity(n, 2);
  J -= Qm * (Qm.transpose() * J);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(J);
  const Eigen::MatrixXd Rfull = qr.matrixQR().topRows(2).triangularView<Eigen::Upper>();
  out.A = Rfull.topLeftCorner<2, 2>();
  out.b = (qr.householderQ().transpose() * ew).head<2>();
  if (std::abs(out.A.determinant()) < 1e-12) return out;
  out.gain = ab(0);
  out.offset = ab(1) - ab(0) * mean_P;
  out.mean_abs_residual = e.cwiseAbs().mean();
  out.residual_variance = std::max(0.0, ew.squaredNorm() - out.b.squaredNorm()) / std::max(1, n - 4);
  out.valid = true;
  return out;
}

}  // namespace murk::estimator
