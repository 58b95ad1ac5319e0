#include "harness/landmark_truth.h"

#include <cmath>
#include <set>

namespace murk {

std::vector<LandmarkTruthRow> LandmarkTruth::Observe(std::int64_t t_ns, int camera, const Eigen::Isometry3d& T_W_C,
                                                     const cv::Mat& depth_m, const estimator::FilterState& x,
                                                     const Eigen::MatrixXd& P) {
  const CameraModel& model = models_[static_cast<std::size_t>(camera)];
  const Eigen::Isometry3d T_C_W = T_W_C.inverse();
  std::vector<LandmarkTruthRow> rows;
  std::set<long> active;
  for (std::size_t i = 0; i < x.landmarks.size(); ++i) {
    const estimator::LandmarkState& l = x.landmarks[i];
    if (!l.active || l.camera != camera) continue;
    active.insert(l.id);
    Eigen::Vector2d uv;
    if (!model.Project(l.bearing(), &uv)) continue;
    auto it = anchors_.find(l.id);
    if (it == anchors_.end()) {
      const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || v < 0 || u >= depth_m.cols || v >= depth_m.rows) continue;
      const double z = depth_m.at<float>(v, u);
      if (!(z > 0.0) || !std::isfinite(z)) continue;
      anchors_.emplace(l.id, Anchor{camera, T_W_C * (z / l.bearing().z() * l.bearing())});
      continue;
    }
    LandmarkTruthRow r;
    r.t_ns = t_ns;
    r.camera = camera;
    r.id = l.id;
    r.rho = l.rho;
    const int k = estimator::LandmarkIndex(static_cast<int>(i));
    r.sigma_rho = std::sqrt(P(k + 2, k + 2));
    const Eigen::Vector3d p_C = T_C_W * it->second.X_W;
    r.true_rho = 1.0 / p_C.norm();
    r.uv = uv;
    if (!model.Project(p_C, &r.uv_true)) r.uv_true.setConstant(NAN);
    rows.push_back(r);
  }
  for (auto it = anchors_.begin(); it != anchors_.end();)  // removed landmarks never come back
    it = (it->second.camera == camera && !active.count(it->first)) ? anchors_.erase(it) : std::next(it);
  return rows;
}

}  // namespace murk
