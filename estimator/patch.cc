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

}  // namespace

ImagePyramid::ImagePyramid(const cv::Mat& image, int levels) {
  cv::Mat f;
  image.convertTo(f, CV_32F);
  levels_.push_back(f);
  for (int l = 1; l < levels; ++l) {
    cv::Mat down;
    cv::pyrDown(levels_.back(), down);
    levels_.push_back(down);
  }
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
