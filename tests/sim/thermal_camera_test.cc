#include "sim/thermal_camera.h"

#include <gtest/gtest.h>

#include <cmath>

namespace murk::sim {
namespace {

ThermalCameraParams Small() {
  ThermalCameraParams p;
  p.intrinsics = {64, 48, 60, 60, 31.5, 23.5, 0, 0, 0, 0};
  p.fpn_gain_sigma = p.fpn_offset_sigma_counts = p.fpn_column_sigma_counts = 0;
  p.drift_counts_per_rt_s = 0;
  p.ffc_period_s = 0;
  return p;
}

// A render in which every pixel sees geom 0 at 3 m.
struct UniformScene {
  explicit UniformScene(const ThermalCamera& cam)
      : ids(cam.geometry().render_view().height, cam.geometry().render_view().width, CV_32S, cv::Scalar(0)),
        depth(ids.size(), CV_32F, cv::Scalar(3.0f)) {}
  cv::Mat ids, depth;
};

ThermalMaterial Flat(double t_c) { return {"m", t_c, 0.95, 0.0, 1.0}; }

// The raw counts as doubles.
cv::Mat Counts(const Image& img) {
  cv::Mat f;
  cv::Mat(img.height, img.width, CV_16U, const_cast<std::uint8_t*>(img.data.data())).convertTo(f, CV_64F);
  return f;
}

double MeanCounts(const Image& img) { return cv::mean(Counts(img))[0]; }


TEST(ThermalCamera, BandRadianceMatchesThePlanckBandFraction) {
  // 8–14 µm holds 37.6 % of a 300 K blackbody: L = 0.376·σT⁴/π.
  const double sigma = 5.670374e-8, T = 300.0;
  EXPECT_NEAR(BandRadiance(T - 273.15), 0.376 * sigma * std::pow(T, 4) / M_PI, 0.02 * 55.0);
}

TEST(ThermalCamera, CountsIncreaseMonotonicallyWithTemperature) {
  double previous = -1.0;
  for (double t = -20.0; t <= 150.0; t += 5.0) {
    ThermalCameraParams p = Small();
    p.netd_K = 0;
    p.reference_counts = 2000;  // room for 150 °C in 14 bits
    p.counts_per_K = 20;
    ThermalCamera cam(p, 18.0, {Flat(t)}, {}, 1);
    UniformScene s(cam);
    const double c = MeanCounts(cam.Form(s.ids, s.depth, {}, 0).image);
    EXPECT_GT(c, previous) << t;
    previous = c;
  }
}

TEST(ThermalCamera, TemporalNoiseMatchesNetd) {
  ThermalCameraParams p = Small();
  ThermalCamera cam(p, 18.0, {Flat(p.reference_temperature_c)}, {}, 7);
  UniformScene s(cam);
  const int frames = 200;
  cv::Mat sum = cv::Mat::zeros(p.intrinsics.height, p.intrinsics.width, CV_64F), sum_sq = sum.clone();
  for (int k = 0; k < frames; ++k) {
    const cv::Mat f = Counts(cam.Form(s.ids, s.depth, {}, k * 33'333'333LL).image);
    sum += f;
    sum_sq += f.mul(f);
  }
  const cv::Mat var = sum_sq / frames - (sum / frames).mul(sum / frames);
  cv::Mat sd;
  cv::sqrt(var * (frames / (frames - 1.0)), sd);
  const double measured_K = cv::mean(sd)[0] / p.counts_per_K;
  EXPECT_NEAR(measured_K, p.netd_K, 0.2 * p.netd_K) << measured_K;
  std::printf("temporal noise %.4f K (NETD %.4f K)\n", measured_K, p.netd_K);
}

TEST(ThermalCamera, FlatFieldCorrectionFreezesFlaggedFramesAndResetsDrift) {
  ThermalCameraParams p = Small();
  p.ffc_period_s = 1.0;
  p.ffc_duration_s = 0.4;
  p.drift_counts_per_rt_s = 50.0;  // visible drift
  ThermalCamera cam(p, 18.0, {Flat(25.0)}, {}, 3);
  UniformScene s(cam);
  Image before;
  int frozen = 0;
  // The FFC starts with the first frame at or after the period.
  const std::int64_t frame_ns = 33'333'333LL, start = (1'000'000'000LL / frame_ns + 1) * frame_ns;
  for (int k = 0; k <= 60; ++k) {
    const std::int64_t t = k * frame_ns;
    const Image img = cam.Form(s.ids, s.depth, {}, t).image;
    const bool in_ffc = t >= start && t < start + 400'000'000LL;
    EXPECT_EQ(img.frozen, in_ffc) << k;
    if (in_ffc) {
      ++frozen;
      EXPECT_EQ(img.data, before.data) << k;  // the last frame before the FFC, repeated
      EXPECT_EQ(img.t_ns, t);
    } else if (t >= start) {
      EXPECT_NE(img.data, before.data);
    } else {
      before = img;
    }
  }
  EXPECT_EQ(frozen, (400'000'000LL - 1) / frame_ns + 1);  // the frames within 0.4 s
}

// An FFC forced before the first frame has nothing to repeat: the camera
// forms a frame (not flagged) and freezes from then on.
TEST(ThermalCamera, FfcBeforeTheFirstFrameFormsAFrame) {
  ThermalCameraParams p = Small();
  ThermalCamera cam(p, 18.0, {Flat(25.0)}, {}, 3);
  UniformScene s(cam);
  cam.ForceFfc(0);
  EXPECT_FALSE(cam.Frozen(0));
  const Image first = cam.Form(s.ids, s.depth, {}, 0).image;
  EXPECT_FALSE(first.frozen);
  EXPECT_EQ(first.data.size(), 2u * p.intrinsics.width * p.intrinsics.height);
  EXPECT_TRUE(cam.Frozen(33'333'333));
  const Image second = cam.Form(cv::Mat(), cv::Mat(), {}, 33'333'333).image;  // no render needed
  EXPECT_TRUE(second.frozen);
  EXPECT_EQ(second.data, first.data);
}


// The raw counts of a noise-free Small() camera facing a wall of material
// `m` at `depth_m`, moved sideways by `shift_m`: the wall a plane whose
// detail is baked, or (`baked` false) a surface without a chart, whose
// detail is evaluated per pixel.
cv::Mat WallCounts(const ThermalMaterial& m, double depth_m, double shift_m, bool baked = true) {
  ThermalCameraParams p = Small();
  p.netd_K = 0;
  GeomSurface wall;
  if (baked) {
    wall.shape = GeomSurface::Shape::kPlane;
    wall.T_W_G.translation() = Eigen::Vector3d(0.0, 0.0, depth_m);
    wall.size = {10.0, 10.0, 0.1};
  }
  ThermalCamera cam(p, 18.0, {m}, {wall}, 5);
  UniformScene s(cam);
  s.depth.setTo(depth_m);
  ImagingConditions c;
  c.T_W_C.translation() = Eigen::Vector3d(shift_m, 0.0, 0.0);
  return Counts(cam.Form(s.ids, s.depth, c, 0).image);
}

// A wall of fine surface detail (lattice 10 cm) at distance d: the pixel's
// footprint is d/f = d/60 m.  At 3 m (5 cm/px) no octave is resolved and the
// wall is flat; at 0.5 m (8 mm/px) the detail shows, and it is fixed to the
// wall: moving the camera by one footprint sideways moves the image by one
// pixel.
TEST(ThermalCamera, SurfaceDetailIsFixedToTheWallAndFadesWhereThePixelCannotResolveIt) {
  const ThermalCameraParams p = Small();
  ThermalMaterial m = Flat(p.reference_temperature_c);
  m.detail_amplitude_K = 0.5;
  m.detail_scale_m = 0.1;
  for (bool baked : {true, false}) {
    auto form = [&](double depth_m, double shift_m) { return WallCounts(m, depth_m, shift_m, baked); };
    cv::Scalar mean, sd;
    cv::meanStdDev(form(3.0, 0.0), mean, sd);
    EXPECT_LT(sd[0], 0.5) << "unresolved detail must not alias; baked " << baked;
    const cv::Mat near = form(0.5, 0.0);
    cv::meanStdDev(near, mean, sd);
    EXPECT_GT(sd[0], 0.1 * m.detail_amplitude_K * p.counts_per_K) << "baked " << baked;
    const double std_near = sd[0];
    const cv::Mat moved = form(0.5, 0.5 / 60.0);
    const cv::Rect inner(2, 2, near.cols - 5, near.rows - 4);
    double max_diff;
    cv::minMaxLoc(cv::abs(moved(inner) - near(inner + cv::Point(1, 0))), nullptr, &max_diff);
    EXPECT_LT(max_diff, 0.1 * std_near) << "std " << std_near << "; baked " << baked;
  }
  // The bake is the noise: the two images agree within a few per cent of
  // the detail's contrast.
  cv::Scalar mean, sd, diff_mean, diff_sd;
  const cv::Mat baked = WallCounts(m, 0.5, 0.0, true), evaluated = WallCounts(m, 0.5, 0.0, false);
  cv::meanStdDev(evaluated, mean, sd);
  cv::meanStdDev(baked - evaluated, diff_mean, diff_sd);
  EXPECT_LT(diff_sd[0], 0.05 * sd[0]);
}

// The temperature texture is computed on a camera-fixed grid of 4 pixels;
// where the grid is coarser than the texture's finest octave (a radiator's
// 0.3 m texture at 1.5 m through a 60 px lens: 0.1 m per grid step) those
// octaves fade, so that a camera moved by one pixel's footprint sees the
// same image moved by one pixel, not a pattern that travels with it.
TEST(ThermalCamera, TemperatureTextureStaysOnTheWallWhereTheGridIsCoarse) {
  ThermalMaterial m = Flat(Small().reference_temperature_c);
  m.texture_amplitude_K = 3.0;
  m.texture_scale_m = 0.3;
  const double depth = 1.5;
  const cv::Mat here = WallCounts(m, depth, 0.0), moved = WallCounts(m, depth, depth / 60.0);
  const cv::Rect inner(4, 4, here.cols - 9, here.rows - 8);
  cv::Scalar mean, sd;
  cv::meanStdDev(here(inner), mean, sd);
  cv::Scalar rms_mean, rms;
  cv::meanStdDev(moved(inner) - here(inner + cv::Point(1, 0)), rms_mean, rms);
  std::printf("texture std %.2f counts, moved by a pixel: rms mismatch %.2f counts\n", sd[0], rms[0]);
  EXPECT_GT(sd[0], 2.0);  // the coarse octave is still there
  EXPECT_LT(rms[0], 0.1 * sd[0]);
}

}  // namespace
}  // namespace murk::sim
