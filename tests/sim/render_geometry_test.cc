// The rendered colour image agrees with the camera model: the seam of the
// target board (x = 0, y = 0), seen with a slight roll so that it crosses
// the pixel columns at every phase, lies where the model projects it
// (render through CameraGeometry::Linear, 50 % crossing of the edge).  The
// thermal image, formed per camera pixel from the nearest render pixel's
// geom id, does not pass this yet (docs/estimator.md, known limits).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "models/vehicle_spec.h"
#include "sim/camera_geometry.h"
#include "sim/renderer.h"
#include "sim/world.h"

namespace murk::sim {
namespace {

const std::string kRoot = MURK_SOURCE_DIR;

// Mean over the middle rows of (the edge's 50 % crossing − the model's seam), px.
double SeamOffset(const CameraIntrinsics& k, double y_offset) {
  WorldParams p;
  p.environment.path = kRoot + "/tests/data/target_board.xml";
  p.vehicle.path = kRoot + "/models/vehicles/m100.yaml";
  p.start_position_m = Eigen::Vector3d(-30, 0, 0);
  World world(p, LoadVehicleSpec(p.vehicle.path));
  const CameraGeometry g(k);
  RenderView view = g.render_view();
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // C's x = −W y, y = −W z, z = W x
  view.T_W_C.linear() = R * Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  view.T_W_C.translation() = Eigen::Vector3d(-3.0, y_offset, 1.0);
  Renderer renderer(world.model(), view.width, view.height, false);
  cv::Mat rgb, depth, gray, gray_f;
  renderer.RenderColor(world.model(), world.data(), view, &rgb, &depth);
  cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
  gray.convertTo(gray_f, CV_32F);
  const cv::Mat image = g.Linear(gray_f);
  const CameraModel model(k);
  const Eigen::Isometry3d T_C_W = view.T_W_C.inverse();
  double sum = 0;
  int n = 0;
  for (int v = k.height / 4; v < 3 * k.height / 4; ++v) {
    // The model's seam at row v: bisect z on the line (0, 0, z).
    double lo = -5, hi = 7;
    Eigen::Vector2d uv;
    for (int it = 0; it < 60; ++it) {
      const double z = 0.5 * (lo + hi);
      model.Project(T_C_W * Eigen::Vector3d(0, 0, z), &uv);
      (uv.y() > v ? lo : hi) = z;
    }
    const float* row = image.ptr<float>(v);
    const float mid = 0.5f * (row[5] + row[k.width - 6]);
    for (int u = 1; u < k.width; ++u)
      if ((row[u - 1] - mid) * (row[u] - mid) <= 0 && row[u - 1] != row[u]) {
        sum += (u - 1) + (mid - row[u - 1]) / (row[u] - row[u - 1]) - uv.x();
        ++n;
        break;
      }
  }
  EXPECT_GT(n, k.height / 4);
  return n ? sum / n : NAN;
}

TEST(RenderGeometry, TheBoardSeamLiesWhereTheModelProjectsIt) {
  const CameraIntrinsics thermal{640, 512, 765.0, 765.0, 319.5, 255.5, -0.05, 0.0, 0.0, 0.0};
  const CameraIntrinsics visible{644, 482, 455.0, 455.0, 321.5, 240.5, -0.08, 0.02, 0.0, 0.0};
  for (const auto& [name, k] : {std::pair{"thermal", thermal}, std::pair{"visible", visible}})
    for (double y : {0.0, 0.4, -0.6}) {
      const double offset = SeamOffset(k, y);
      std::printf("%s intrinsics, camera at y %+.1f m: seam %+.3f px from the model\n", name, y, offset);
      EXPECT_NEAR(offset, 0.0, 0.15);  // measured: within 0.094 px
    }
}

}  // namespace
}  // namespace murk::sim
