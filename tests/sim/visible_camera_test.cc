#include "sim/visible_camera.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/renderer.h"
#include "sim/thermal_camera.h"
#include "sim/world.h"
#include "target_board.h"

namespace murk::sim {
namespace {

// A camera at (−d, 0, 1) looking along +x at the board.
Eigen::Isometry3d FacingBoard(double d) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // columns: C's x = −W y, y = −W z, z = W x
  T.translation() = Eigen::Vector3d(-d, 0, 1);
  return T;
}

// Noise-free, linear, fixed-exposure camera: output = 255·clamp(J', 0, 1).
VisibleCameraParams LinearCamera() {
  VisibleCameraParams p;
  p.intrinsics = {160, 120, 120, 120, 79.5, 59.5, 0, 0, 0, 0};
  p.full_well_e = 1e9;
  p.read_noise_e = 0;
  p.exposure_max = 1;
  p.gain_max = 1;
  p.target_mean = 0.9;
  p.gamma = 1.0;
  return p;
}

// Mean of the left (white) minus the right (black) half, away from the seam.
double Contrast(const cv::Mat& img) {
  const int w = img.cols, h = img.rows;
  const cv::Rect left(w / 8, h / 4, w / 4, h / 2), right(5 * w / 8, h / 4, w / 4, h / 2);
  return cv::mean(img(left))[0] - cv::mean(img(right))[0];
}

cv::Mat AsMat(const Image& image) {
  const int type = image.format == Image::Format::kMono8 ? CV_8U : CV_16U;
  cv::Mat m(image.height, image.width, type, const_cast<std::uint8_t*>(image.data.data()));
  cv::Mat f;
  m.convertTo(f, CV_64F);
  return f;
}

// Koschmieder: the visible contrast of the board falls as exp(−β·d) (within
// 10 %), the thermal contrast through the same fog hardly changes.
TEST(Fog, VisibleContrastFollowsBeerLambertThermalStays) {
  World world = testing::TargetBoardWorld();
  FogParams fog_params;
  fog_params.enabled = true;
  fog_params.visibility_m = 20.0;
  fog_params.density_variation = 0.0;
  fog_params.lwir_ratio = 0.02;
  const FogField fog(fog_params, 1);
  const double beta = fog_params.beta_visible_1_m();

  const ThermalCameraParams tp = testing::NoiselessThermal({160, 128, 120, 120, 79.5, 63.5, 0, 0, 0, 0});
  const std::vector<ThermalMaterial> per_geom = testing::BoardMaterials(world);

  Renderer renderer(world.model(), 400, 400, false);
  for (double d : {2.0, 5.0, 10.0}) {
    VisibleCamera clear_cam(LinearCamera(), 1), foggy_cam(LinearCamera(), 1);
    ThermalCamera clear_t(tp, 18.0, per_geom, GeomSurfaces(world), 2), foggy_t(tp, 18.0, per_geom, GeomSurfaces(world), 2);
    ImagingConditions clear, foggy;
    clear.T_W_C = foggy.T_W_C = FacingBoard(d);
    foggy.fog = &fog;
    RenderView v = clear_cam.geometry().render_view();
    v.T_W_C = clear.T_W_C;
    cv::Mat rgb, depth, ids, tdepth;
    renderer.RenderColor(world.model(), world.data(), v, &rgb, &depth);
    const double c0 = Contrast(AsMat(clear_cam.Form(rgb, depth, clear, 0).image));
    const double c1 = Contrast(AsMat(foggy_cam.Form(rgb, depth, foggy, 0).image));
    ASSERT_GT(c0, 100.0) << d;  // the board is resolved
    // The patches are off the optical axis: their rays are longer than d.
    const double range = d * cv::mean(clear_cam.geometry().ray_scale()(
                                 cv::Rect(20, 30, 40, 60)))[0];
    const double expected = std::exp(-beta * range);
    EXPECT_NEAR(c1 / c0, expected, 0.1 * expected) << "d = " << d;

    RenderView vt = clear_t.geometry().render_view();
    vt.T_W_C = clear.T_W_C;
    renderer.RenderGeomIds(world.model(), world.data(), vt, &ids, &tdepth);
    const double t0 = Contrast(AsMat(clear_t.Form(ids, tdepth, clear, 0).image));
    const double t1 = Contrast(AsMat(foggy_t.Form(ids, tdepth, foggy, 0).image));
    ASSERT_GT(t0, 300.0) << d;  // 20 K of contrast
    EXPECT_GT(t1 / t0, 0.95) << "d = " << d;
    std::printf("d %4.1f m (range %.2f m): visible contrast ratio %.3f, exp(-beta range) %.3f; thermal %.3f\n",
                d, range, c1 / c0, expected, t1 / t0);
  }
}

TEST(VisibleCamera, DarknessGivesADarkNoisyImageAtMaximumGain) {
  World world = testing::TargetBoardWorld();
  VisibleCameraParams p;
  p.intrinsics = {160, 120, 120, 120, 79.5, 59.5, 0, 0, 0, 0};
  VisibleCamera cam(p, 3);
  // A black render: no light at all.
  const RenderView& v = cam.geometry().render_view();
  const cv::Mat rgb = cv::Mat::zeros(v.height, v.width, CV_8UC3);
  const cv::Mat depth(v.height, v.width, CV_32F, cv::Scalar(5.0f));
  ImagingConditions c;
  CameraFrame f;
  for (int k = 0; k < 10; ++k) f = cam.Form(rgb, depth, c, k);
  EXPECT_NEAR(cam.exposure_gain(), p.exposure_max * p.gain_max, 1e-6);
  const cv::Mat img = AsMat(f.image);
  cv::Scalar mean, stddev;
  cv::meanStdDev(img, mean, stddev);
  EXPECT_LT(mean[0], 60.0);   // dark
  EXPECT_GT(stddev[0], 3.0);  // read noise amplified by the gain
}

}  // namespace
}  // namespace murk::sim
