#include "estimator/feature_candidates.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "models/thermal_agc.h"

namespace murk::estimator {

cv::Mat DetectionImage(const cv::Mat& image) {
  if (image.type() == CV_8U) return image;
  CV_Assert(image.type() == CV_16U);
  const cv::Mat counts = image.isContinuous() ? image : image.clone();
  cv::Mat out(image.size(), CV_8U);
  PlateauEqualise(counts.ptr<std::uint16_t>(), counts.total(), out.ptr<std::uint8_t>());
  return out;
}

namespace {

// The detection levels first..last of an 8-bit image with their normalised
// Sobel gradients (a unit step gives 1).
struct DetectionPyramid {
  std::vector<cv::Mat> image, gx, gy;  // indexed by level; empty below first_level
  DetectionPyramid(const cv::Mat& img8, const CornerParams& p) {
    image.resize(p.last_level + 1);
    gx.resize(p.last_level + 1);
    gy.resize(p.last_level + 1);
    image[0] = img8;
    for (int l = 1; l <= p.last_level; ++l) cv::pyrDown(image[l - 1], image[l]);
    for (int l = p.first_level; l <= p.last_level; ++l) {
      cv::Sobel(image[l], gx[l], CV_32F, 1, 0, 3, 1.0 / 8.0);
      cv::Sobel(image[l], gy[l], CV_32F, 0, 1, 3, 1.0 / 8.0);
    }
  }
};

// s(u): λ_min of the structure tensor summed over the levels' 7×7 windows;
// 0 where a window does not fit.
double MultilevelShiTomasi(const DetectionPyramid& pyr, cv::Point2f uv, const CornerParams& p) {
  double sxx = 0, syy = 0, sxy = 0;
  for (int l = p.first_level; l <= p.last_level; ++l) {
    const float scale = 1.0f / static_cast<float>(1 << l);
    const int x = static_cast<int>(std::lround(uv.x * scale)), y = static_cast<int>(std::lround(uv.y * scale));
    const cv::Mat& gx = pyr.gx[l];
    const cv::Mat& gy = pyr.gy[l];
    if (x < 4 || y < 4 || x >= gx.cols - 4 || y >= gx.rows - 4) return 0.0;  // Sobel's own border too
    for (int v = y - 3; v <= y + 3; ++v) {
      const float* rx = gx.ptr<float>(v);
      const float* ry = gy.ptr<float>(v);
      for (int u = x - 3; u <= x + 3; ++u) {
        sxx += rx[u] * rx[u];
        syy += ry[u] * ry[u];
        sxy += rx[u] * ry[u];
      }
    }
  }
  sxx /= 49.0;
  syy /= 49.0;
  sxy /= 49.0;
  return 0.5 * (sxx + syy - std::sqrt((sxx - syy) * (sxx - syy) + 4.0 * sxy * sxy));
}

}  // namespace

std::vector<double> ShiTomasiScores(const cv::Mat& image8, const std::vector<cv::Point2f>& uv,
                                    const CornerParams& params) {
  const DetectionPyramid pyr(image8, params);
  std::vector<double> scores;
  scores.reserve(uv.size());
  for (const cv::Point2f& u : uv) scores.push_back(MultilevelShiTomasi(pyr, u, params));
  return scores;
}

std::vector<CornerCandidate> DetectCorners(const cv::Mat& image, const cv::Mat& mask,
                                           const CornerParams& params, CameraId camera) {
  const DetectionPyramid pyr(DetectionImage(image), params);
  const cv::Size size = pyr.image[0].size();
  const float border = static_cast<float>(std::max(params.border_px, 4));
  std::vector<CornerCandidate> scored;
  for (int l = params.first_level; l <= params.last_level; ++l) {
    std::vector<cv::KeyPoint> keypoints;
    cv::FAST(pyr.image[l], keypoints, params.fast_threshold, true);
    const float to_level0 = static_cast<float>(1 << l);
    for (const auto& k : keypoints) {
      const cv::Point2f uv = k.pt * to_level0;
      if (uv.x < border || uv.y < border || uv.x >= size.width - border || uv.y >= size.height - border) continue;
      if (!mask.empty() && mask.at<std::uint8_t>(static_cast<int>(uv.y), static_cast<int>(uv.x)) == 0) continue;
      const double score = MultilevelShiTomasi(pyr, uv, params);
      if (score >= params.min_score) scored.push_back({camera, uv, score});
    }
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
  std::vector<int> filled(params.bucket_cols * params.bucket_rows, 0);
  std::vector<CornerCandidate> out;
  const float d2 = static_cast<float>(params.min_distance_px * params.min_distance_px);
  for (const auto& c : scored) {
    const int bx = std::min(params.bucket_cols - 1, static_cast<int>(c.uv.x * params.bucket_cols / size.width));
    const int by = std::min(params.bucket_rows - 1, static_cast<int>(c.uv.y * params.bucket_rows / size.height));
    int& n = filled[by * params.bucket_cols + bx];
    if (n >= params.per_bucket) continue;
    const bool crowded = std::any_of(out.begin(), out.end(), [&](const CornerCandidate& o) {
      const cv::Point2f d = o.uv - c.uv;
      return d.dot(d) < d2;
    });
    if (crowded) continue;
    ++n;
    out.push_back(c);
  }
  return out;
}

std::vector<CornerCandidate> BestAcrossCameras(const std::vector<std::vector<CornerCandidate>>& per_camera,
                                               const CornerParams& params) {
  std::vector<CornerCandidate> all;
  for (const auto& c : per_camera) all.insert(all.end(), c.begin(), c.end());
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.score > b.score; });
  if (static_cast<int>(all.size()) > params.max_candidates) all.resize(params.max_candidates);
  return all;
}

}  // namespace murk::estimator
