// Scores the filter's landmarks against the simulator's truth.  When a
// landmark (by its id) first appears after an update of its camera, its
// pixel u₀ = π(μ̂) and the frame's rendered depth Z(u₀) give the true point
// it was cut from,
//   X_W = T_W_C · (Z(u₀)/μ̂_z · μ̂),
// and at every later frame of that camera (true pose T_W_C at the exposure)
//   pixel error   e = |π(μ̂) − π(T_W_C⁻¹·X_W)|          (tracking drift),
//   depth error   ln(ρ̂·‖T_W_C⁻¹·X_W‖)                  (> 0: believed nearer).
// The filter never sees any of this; it is what a run bundle's
// landmarks.csv holds.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <vector>

#include "estimator/ekf_state.h"
#include "models/camera_model.h"

namespace murk {

struct LandmarkTruthRow {
  std::int64_t t_ns{0};
  int camera{0};
  long id{0};
  double rho{0.0};        // estimate, 1/m
  double sigma_rho{0.0};
  double true_rho{0.0};   // 1/‖p_C‖ of the point it was cut from
  Eigen::Vector2d uv{Eigen::Vector2d::Zero()};       // π(μ̂)
  Eigen::Vector2d uv_true{Eigen::Vector2d::Zero()};  // NaN when the point left the image
  double PixelError() const { return (uv - uv_true).norm(); }
};

class LandmarkTruth {
 public:
  explicit LandmarkTruth(const std::array<CameraModel, estimator::kCameras>& models) : models_(models) {}

  /// One processed frame of `camera`: x and P after its update, T_W_C the
  /// true camera pose at the exposure, depth_m the frame's z-depth (CV_32F).
  /// Rows for the camera's landmarks already seen before; new ones are
  /// anchored (and have no row yet).
  std::vector<LandmarkTruthRow> Observe(std::int64_t t_ns, int camera, const Eigen::Isometry3d& T_W_C,
                                        const cv::Mat& depth_m, const estimator::FilterState& x,
                                        const Eigen::MatrixXd& P);

 private:
  struct Anchor {
    int camera;
    Eigen::Vector3d X_W;
  };
  std::array<CameraModel, estimator::kCameras> models_;
  std::map<long, Anchor> anchors_;
};

}  // namespace murk
