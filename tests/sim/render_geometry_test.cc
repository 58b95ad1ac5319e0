// The rendered colour image agrees with the camera model: the seam of the
// target board (x = 0, y = 0), seen with a slight roll so that it crosses
// the pixel columns at every phase, lies where the model projects it
// (render through CameraGeometry::Linear, 50 % crossing of the edge), and so
// does the thermal image, whose radiance is formed on the render grid and
// resampled the same way (formed per camera pixel from the nearest render
// pixel's geom id, its edge landed −0.23, −0.08, +0.39 px off).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "sim/camera_geometry.h"
#include "sim/renderer.h"
#include "sim/thermal_camera.h"
#include "sim/world.h"
#include "target_board.h"

namespace murk::sim {
namespace {

// A camera facing the board's seam from (−3, y, 1) m with a 0.03 rad roll.
Eigen::Isometry3d FacingSeam(double y_offset) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // C's x = −W y, y = −W z, z = W x
  T.linear() = R * Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-3.0, y_offset, 1.0);
  return T;
}

// Mean over the middle rows of (the edge's 50 % crossing − the model's
// seam) in `image` (CV_32F, the camera's pixels), px.
double SeamOffset(const cv::Mat& image, const CameraModel& model, const Eigen::Isometry3d& T_W_C) {
  const CameraIntrinsics& k = model.intrinsics();
  const Eigen::Isometry3d T_C_W = T_W_C.inverse();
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

const CameraIntrinsics kThermal{640, 512, 765.0, 765.0, 319.5, 255.5, -0.05, 0.0, 0.0, 0.0};
const CameraIntrinsics kVisible{644, 482, 455.0, 455.0, 321.5, 240.5, -0.08, 0.02, 0.0, 0.0};

TEST(RenderGeometry, TheBoardSeamLiesWhereTheModelProjectsIt) {
  World world = testing::TargetBoardWorld();
  for (const auto& [name, k] : {std::pair{"thermal", kThermal}, std::pair{"visible", kVisible}})
    for (double y : {0.0, 0.4, -0.6}) {
      const CameraGeometry g(k);
      RenderView view = g.render_view();
      view.T_W_C = FacingSeam(y);
      Renderer renderer(world.model(), view.width, view.height, false);
      cv::Mat rgb, depth, gray, gray_f;
      renderer.RenderColor(world.model(), world.data(), view, &rgb, &depth);
      cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
      gray.convertTo(gray_f, CV_32F);
      const double offset = SeamOffset(g.Linear(gray_f), g.model(), view.T_W_C);
      std::printf("%s intrinsics, camera at y %+.1f m: seam %+.3f px from the model\n", name, y, offset);
      EXPECT_NEAR(offset, 0.0, 0.15);  // measured: within 0.094 px
    }
}

// Supersampled 2 × 2 and averaged, the seam stays where the model projects
// it, and it is anti-aliased: its step spreads over more pixels than the
// single-sample render's (a pixel integrates its area).
TEST(RenderGeometry, SupersampledSeamStaysInPlaceAndIsSmoother) {
  World world = testing::TargetBoardWorld();
  const CameraGeometry g(kVisible);
  for (double y : {0.0, 0.4}) {
    RenderView view = g.render_view();
    view.T_W_C = FacingSeam(y);
    const RenderView fine = Supersampled(view, 2);
    Renderer renderer(world.model(), fine.width, fine.height, false);
    cv::Mat rgb, depth, gray, gray_f, single_rgb, single_f;
    renderer.RenderColor(world.model(), world.data(), fine, &rgb, &depth);
    cv::resize(rgb, rgb, cv::Size(view.width, view.height), 0, 0, cv::INTER_AREA);
    cv::cvtColor(rgb, gray, cv::COLOR_RGB2GRAY);
    gray.convertTo(gray_f, CV_32F);
    const double offset = SeamOffset(g.Linear(gray_f), g.model(), view.T_W_C);
    EXPECT_NEAR(offset, 0.0, 0.15) << y;
    renderer.RenderColor(world.model(), world.data(), view, &single_rgb, &depth);
    cv::cvtColor(single_rgb, gray, cv::COLOR_RGB2GRAY);
    gray.convertTo(single_f, CV_32F);
    // Intermediate render pixels (neither side's level) along the seam.
    auto intermediate = [&](const cv::Mat& im) {
      int n = 0;
      double lo, hi;
      cv::minMaxLoc(im, &lo, &hi);
      for (int v = im.rows / 4; v < 3 * im.rows / 4; ++v)
        for (int u = 0; u < im.cols; ++u) {
          const float x = im.at<float>(v, u);
          n += x > lo + 0.1 * (hi - lo) && x < hi - 0.1 * (hi - lo);
        }
      return n;
    };
    EXPECT_GT(intermediate(gray_f), intermediate(single_f) + 20) << y;
    std::printf("supersampled 2x2, camera at y %+.1f m: seam %+.3f px from the model; %d vs %d edge pixels\n", y,
                offset, intermediate(gray_f), intermediate(single_f));
  }
}

// The thermal camera forms its image from a geom-id render: the hot half's
// edge in the counts must lie where the model projects the seam too.
TEST(RenderGeometry, TheThermalImageEdgeLiesWhereTheModelProjectsIt) {
  World world = testing::TargetBoardWorld();
  const ThermalCameraParams tp = testing::NoiselessThermal(kThermal);
  const std::vector<ThermalMaterial> per_geom = testing::BoardMaterials(world);
  for (double y : {0.0, 0.4, -0.6}) {
    ThermalCamera camera(tp, 18.0, per_geom, GeomSurfaces(world), 2);
    ImagingConditions c;
    c.T_W_C = FacingSeam(y);
    RenderView view = camera.geometry().render_view();
    view.T_W_C = c.T_W_C;
    Renderer renderer(world.model(), view.width, view.height, false);
    cv::Mat ids, depth;
    renderer.RenderGeomIds(world.model(), world.data(), view, &ids, &depth);
    const Image image = camera.Form(ids, depth, c, 0).image;
    cv::Mat counts(image.height, image.width, CV_16U, const_cast<std::uint8_t*>(image.data.data())), counts_f;
    counts.convertTo(counts_f, CV_32F);
    const double offset = SeamOffset(counts_f, camera.geometry().model(), c.T_W_C);
    std::printf("thermal image, camera at y %+.1f m: edge %+.3f px from the model\n", y, offset);
    EXPECT_NEAR(offset, 0.0, 0.15);
  }
}

}  // namespace
}  // namespace murk::sim
