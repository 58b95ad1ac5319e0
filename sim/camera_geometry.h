// The link between an ideal pinhole render and a real camera with lens
// distortion (models/camera_model.h): the render view that covers the whole
// distorted image, and per output pixel the render pixel to sample (for
// cv::remap), the unit ray in C, and the ray length per unit Z.
//
// Output pixel (u, v) → x_d = ((u − cx)/fx, (v − cy)/fy) → x_n = undistort(x_d)
// → render pixel (f·x_n + cx_r, f·y_n + cy_r);  range = Z·‖(x_n, 1)‖.
#pragma once

#include <opencv2/core.hpp>

#include "models/camera_model.h"
#include "sim/renderer.h"

namespace murk::sim {

class CameraGeometry {
 public:
  explicit CameraGeometry(const CameraIntrinsics& intrinsics);

  /// The render view (pose left to the caller) that covers the image.
  const RenderView& render_view() const { return view_; }
  /// cv::remap maps from output pixels to render pixels (CV_32F each).
  const cv::Mat& map_x() const { return map_x_; }
  const cv::Mat& map_y() const { return map_y_; }
  /// ‖(x_n, y_n, 1)‖ per output pixel: range = Z · ray_scale.
  const cv::Mat& ray_scale() const { return ray_scale_; }
  /// x_n, y_n per output pixel (CV_32FC2).
  const cv::Mat& normalized() const { return normalized_; }
  /// x_n, y_n per render pixel: ((u − cx_r)/f, (v − cy_r)/f) (CV_32FC2).
  const cv::Mat& render_normalized() const { return render_normalized_; }
  const CameraModel& model() const { return model_; }

  /// Resamples a render to the camera: bilinear for intensities, nearest for
  /// depth and ids.
  cv::Mat Linear(const cv::Mat& render) const;
  cv::Mat Nearest(const cv::Mat& render) const;

 private:
  CameraModel model_;
  RenderView view_;
  cv::Mat map_x_, map_y_, ray_scale_, normalized_, render_normalized_;
  // The maps in cv::remap's fixed-point form (cv::convertMaps), which it
  // would otherwise derive from map_x_, map_y_ on every call.
  cv::Mat linear_xy_, linear_frac_, nearest_xy_;
};

}  // namespace murk::sim
