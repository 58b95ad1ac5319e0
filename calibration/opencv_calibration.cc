#include "calibration/opencv_calibration.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace murk::calibration {

OpenCvCalibration CalibrateWithOpenCv(const Target& target, const std::vector<Detection>& views, int width,
                                      int height) {
  std::vector<std::vector<cv::Point3f>> object(views.size());
  std::vector<std::vector<cv::Point2f>> image(views.size());
  for (std::size_t v = 0; v < views.size(); ++v)
    for (std::size_t i = 0; i < views[v].size(); ++i) {
      const Eigen::Vector3d p = target.Point(views[v].ids[i]);
      object[v].emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      image[v].emplace_back(static_cast<float>(views[v].uv[i].x()), static_cast<float>(views[v].uv[i].y()));
    }
  cv::Mat K, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  OpenCvCalibration r;
  r.rms_px = cv::calibrateCamera(object, image, cv::Size(width, height), K, dist, rvecs, tvecs, cv::CALIB_FIX_K3,
                                 cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
  r.camera.model = DistortionModel::kRadTan;
  r.camera.width = width;
  r.camera.height = height;
  r.camera.k = {K.at<double>(0, 0), K.at<double>(1, 1), K.at<double>(0, 2), K.at<double>(1, 2)};
  for (int i = 0; i < 4; ++i) r.camera.d[static_cast<std::size_t>(i)] = dist.at<double>(i);
  for (std::size_t v = 0; v < views.size(); ++v) {
    cv::Mat R;
    cv::Rodrigues(rvecs[v], R);
    Eigen::Matrix3d R_C_T;
    cv::cv2eigen(R, R_C_T);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_C_T;
    T.translation() = Eigen::Vector3d(tvecs[v].at<double>(0), tvecs[v].at<double>(1), tvecs[v].at<double>(2));
    r.T_C_T.push_back(T);
  }
  return r;
}

}  // namespace murk::calibration
