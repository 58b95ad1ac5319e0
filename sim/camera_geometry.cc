#include "sim/camera_geometry.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "models/params.h"

namespace murk::sim {

CameraGeometry::CameraGeometry(const CameraIntrinsics& k) : model_(k) {
  const int W = k.width, H = k.height;
  normalized_.create(H, W, CV_32FC2);
  ray_scale_.create(H, W, CV_32F);
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector2d x_d((u - k.cx) / k.fx, (v - k.cy) / k.fy);
      const Eigen::Vector2d x_n = model_.Undistort(x_d);
      // The lens model must be invertible over the image (it folds back
      // beyond some radius for strong distortion or a short focal length).
      if (!x_n.allFinite() || (model_.Distort(x_n) - x_d).norm() * std::max(k.fx, k.fy) > 1e-3)
        throw ConfigError("intrinsics: the distortion (k1, k2, p1, p2) cannot be inverted at pixel (" +
                          std::to_string(u) + ", " + std::to_string(v) + ") with fx " +
                          FormatDouble(k.fx) + ": the lens model folds back inside the image");
      normalized_.at<cv::Vec2f>(v, u) = cv::Vec2f(static_cast<float>(x_n.x()), static_cast<float>(x_n.y()));
      ray_scale_.at<float>(v, u) = static_cast<float>(std::sqrt(1.0 + x_n.squaredNorm()));
      xmin = std::min(xmin, x_n.x());
      xmax = std::max(xmax, x_n.x());
      ymin = std::min(ymin, x_n.y());
      ymax = std::max(ymax, x_n.y());
    }
  // Square-pixel render with the larger focal length, one pixel of margin.
  view_.f_px = std::max(k.fx, k.fy);
  view_.cx = -xmin * view_.f_px + 1.0;
  view_.cy = -ymin * view_.f_px + 1.0;
  view_.width = static_cast<int>(std::ceil((xmax - xmin) * view_.f_px)) + 3;
  view_.height = static_cast<int>(std::ceil((ymax - ymin) * view_.f_px)) + 3;
  if (view_.width > 3 * W || view_.height > 3 * H)
    throw ConfigError("intrinsics: the distortion needs a " + std::to_string(view_.width) + " x " +
                      std::to_string(view_.height) + " render for a " + std::to_string(W) + " x " +
                      std::to_string(H) + " image (more than 3x): reduce k1, k2");
  render_normalized_.create(view_.height, view_.width, CV_32FC2);
  for (int v = 0; v < view_.height; ++v)
    for (int u = 0; u < view_.width; ++u)
      render_normalized_.at<cv::Vec2f>(v, u) = cv::Vec2f(static_cast<float>((u - view_.cx) / view_.f_px),
                                                        static_cast<float>((v - view_.cy) / view_.f_px));
  map_x_.create(H, W, CV_32F);
  map_y_.create(H, W, CV_32F);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const cv::Vec2f x_n = normalized_.at<cv::Vec2f>(v, u);
      map_x_.at<float>(v, u) = static_cast<float>(view_.f_px * x_n[0] + view_.cx);
      map_y_.at<float>(v, u) = static_cast<float>(view_.f_px * x_n[1] + view_.cy);
    }
  cv::convertMaps(map_x_, map_y_, linear_xy_, linear_frac_, CV_16SC2, /*nninterpolation=*/false);
  cv::Mat unused;
  cv::convertMaps(map_x_, map_y_, nearest_xy_, unused, CV_16SC2, /*nninterpolation=*/true);
}

cv::Mat CameraGeometry::Linear(const cv::Mat& render) const {
  cv::Mat out;
  cv::remap(render, out, linear_xy_, linear_frac_, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

cv::Mat CameraGeometry::Nearest(const cv::Mat& render) const {
  cv::Mat out;
  cv::remap(render, out, nearest_xy_, cv::noArray(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  return out;
}

}  // namespace murk::sim
