#include "sim/obscurants.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "models/vehicle_spec.h"
#include "sim/camera_system.h"
#include "sim/obscurant_imaging.h"
#include "sim/world.h"

namespace murk::sim {
namespace {

const std::string kRoot = MURK_SOURCE_DIR;

TEST(DustCloud, DownwashLiftsDustNearTheGroundOnly) {
  DustParams p;
  p.enabled = true;
  DustCloud near(p, 1), high(p, 1);
  for (int k = 0; k < 50; ++k) {
    near.Step(0.02, Eigen::Vector3d(0, 0, 0.5), 1.0, 0.0);
    high.Step(0.02, Eigen::Vector3d(0, 0, 5.0), 1.0, 0.0);
  }
  EXPECT_GT(near.particles().size(), 500u);
  EXPECT_EQ(high.particles().size(), 0u);
  for (const auto& d : near.particles()) EXPECT_GE(d.p_W.z(), 0.0);
}

// Puffs come and go: the number of grains in a fixed 0.5 m cube ahead of the
// hovering vehicle is near zero part of the time and large at others (a
// steady, uniform population of the same mean would hold about its mean in
// every sample: a coefficient of variation of 1/√mean).
TEST(DustCloud, PuffsMakeTheDustAtAPointIntermittent) {
  DustParams p;
  p.enabled = true;
  DustCloud dust(p, 3);
  const Eigen::Vector3d vehicle(0, 0, 0.8), cube(1.2, 0.0, 0.6);
  std::vector<double> counts;
  for (int k = 0; k < 1500; ++k) {  // 30 s in 20 ms steps
    dust.Step(0.02, vehicle, 1.0, 0.0);
    if (k < 250 || k % 5) continue;  // after the first 5 s, every 0.1 s
    int n = 0;
    for (const auto& d : dust.particles()) n += ((d.p_W - cube).cwiseAbs().maxCoeff() < 0.25);
    counts.push_back(n);
  }
  double mean = 0, var = 0;
  for (double c : counts) mean += c;
  mean /= counts.size();
  int sparse = 0;  // samples with less than a tenth of the mean
  for (double c : counts) sparse += (c < 0.1 * mean);
  for (double c : counts) var += (c - mean) * (c - mean);
  const double cv = std::sqrt(var / counts.size()) / mean;
  std::printf("grains in the cube: mean %.1f, cv %.2f (uniform: %.2f), sparse %d of %zu samples; %d puffs\n", mean,
              cv, 1.0 / std::sqrt(mean), sparse, counts.size(), dust.puffs_started());
  EXPECT_GT(mean, 2.0);                        // dust does reach it...
  EXPECT_GT(sparse, static_cast<int>(counts.size() / 20));  // ...but it is often nearly clear there...
  EXPECT_GT(cv, 5.0 / std::sqrt(mean));        // ...and the count swings far beyond Poisson noise
}

// A puff starts compact and spreads (Taylor dispersion); its grains settle
// out and the puff ends.
TEST(DustCloud, APuffSpreadsThinsAndSettles) {
  DustParams p;
  p.enabled = true;
  p.puff_rate_per_s = 1000.0;  // one puff in the first step
  p.max_particles = p.particles_per_puff;
  DustCloud dust(p, 4);
  dust.Step(0.001, Eigen::Vector3d(0, 0, 0.3), 1.0, 0.0);
  ASSERT_EQ(dust.puffs().size(), 1u);
  auto spread = [&] {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& d : dust.particles()) mean += d.p_W;
    mean /= dust.particles().size();
    double s = 0;
    for (const auto& d : dust.particles()) s += (d.p_W - mean).squaredNorm();
    return std::sqrt(s / dust.particles().size() / 3.0);
  };
  const double s0 = spread();
  EXPECT_NEAR(s0, p.puff_radius_m, 0.3 * p.puff_radius_m);
  for (int k = 0; k < 100; ++k) dust.Step(0.02, Eigen::Vector3d(0, 0, 5.0), 1.0, 0.0);  // 2 s, too high for new puffs
  ASSERT_FALSE(dust.particles().empty());
  // σ² ≈ σ0² + 2·u'²·T·(t − T(1 − e^(−t/T))) for the relative velocity u'.
  const double u = p.dispersion_speed_m_s, T = p.eddy_time_s, t = 2.0;
  const double expected = std::sqrt(s0 * s0 + 2 * u * u * T * (t - T * (1 - std::exp(-t / T))));
  EXPECT_GT(spread(), 2.0 * s0);
  EXPECT_NEAR(spread(), expected, 0.4 * expected);
  for (int k = 0; k < 250; ++k) dust.Step(0.02, Eigen::Vector3d(0, 0, 5.0), 1.0, 0.0);  // 7 s in all
  EXPECT_TRUE(dust.particles().empty());
  EXPECT_TRUE(dust.puffs().empty());
}

TEST(FogField, DensityVariesAroundOneAndDrifts) {
  FogParams p;
  p.enabled = true;
  const FogField fog(p, 5);
  double sum = 0, lo = 10, hi = -10;
  for (int i = 0; i < 1000; ++i) {
    const double d = fog.RelativeDensity(Eigen::Vector3d(0.37 * i, 0.11 * i, 1.0), 0.0);
    sum += d;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  EXPECT_NEAR(sum / 1000, 1.0, 0.15);
  EXPECT_LT(lo, 0.8);
  EXPECT_GT(hi, 1.2);
  const Eigen::Vector3d x(1, 2, 3);
  EXPECT_NE(fog.RelativeDensity(x, 0.0), fog.RelativeDensity(x, 30.0));
}

// One grain on the optical axis in front of a far wall, a black scene and a
// grain of radiance 1: a pinhole images it into one pixel weighted by its
// area π(f·a/Z)²; through the lens it becomes a disc of the thin-lens blur
// diameter b = f·D·|1/Z − 1/s| that holds the same area, and at the focus
// distance it is one pixel again.
TEST(DustImaging, AGrainNearTheLensIsABlurDiscHoldingItsArea) {
  const CameraIntrinsics k{200, 200, 455.0, 455.0, 99.5, 99.5, 0.0, 0.0, 0.0, 0.0};
  const CameraGeometry geometry(k);
  const cv::Mat far_wall(k.height, k.width, CV_32F, cv::Scalar(10.0f));
  const double a = 1e-4;
  LensParams lens;  // 3.5 mm, f/2, focused at 3 m
  auto splat = [&](double z, const LensParams* l) {
    const std::vector<DustParticle> grain{{Eigen::Vector3d(0, 0, z), Eigen::Vector3d::Zero(), 0.0, 0}};
    cv::Mat J = cv::Mat::zeros(k.height, k.width, CV_32F);
    SplatDust(grain, a, geometry, Eigen::Isometry3d::Identity(), far_wall, nullptr, l,
              [](const Eigen::Vector3d&, int, int) { return std::pair<double, double>(1.0, 1.0); }, &J);
    return J;
  };
  for (const double z : {0.1, 0.2, 0.3}) {
    const double area = M_PI * std::pow(k.fx * a / z, 2);
    const cv::Mat pinhole = splat(z, nullptr), blurred = splat(z, &lens);
    EXPECT_EQ(cv::countNonZero(pinhole), 1) << z;
    EXPECT_NEAR(cv::sum(pinhole)[0], area, 1e-6 * area) << z;
    EXPECT_NEAR(cv::sum(blurred)[0], area, 1e-6 * area) << z;
    const double b = k.fx * 3.5e-3 / 2.0 * (1.0 / z - 1.0 / 3.0);
    const double R = std::hypot(k.fx * a / z, b / 2);
    const int n = cv::countNonZero(blurred);
    EXPECT_GE(n, M_PI * std::pow(R - 0.5, 2)) << z;
    EXPECT_LE(n, M_PI * std::pow(R + 0.75, 2)) << z;
    double lo, hi;
    cv::minMaxLoc(blurred, &lo, &hi, nullptr, nullptr, blurred > 0);
    EXPECT_FLOAT_EQ(static_cast<float>(lo), static_cast<float>(hi)) << z;  // a uniform disc
    std::printf("Z %.1f m: blur %.1f px, disc of %d px (π R² = %.1f)\n", z, b, n, M_PI * R * R);
  }
  EXPECT_EQ(cv::countNonZero(splat(3.0, &lens)), 1);
  // A scene nearer than the grain hides it.
  const cv::Mat near_wall(k.height, k.width, CV_32F, cv::Scalar(0.05f));
  cv::Mat J = cv::Mat::zeros(k.height, k.width, CV_32F);
  const std::vector<DustParticle> grain{{Eigen::Vector3d(0, 0, 0.2), Eigen::Vector3d::Zero(), 0.0, 0}};
  SplatDust(grain, a, geometry, Eigen::Isometry3d::Identity(), near_wall, nullptr, &lens,
            [](const Eigen::Vector3d&, int, int) { return std::pair<double, double>(1.0, 1.0); }, &J);
  EXPECT_EQ(cv::countNonZero(J), 0);
}

// The dark mine drift twice, the M100 on its floor with its rotors at 80 %
// of hover thrust (it stays on the ground and its downwash lifts dust):
// cameras of the same rig and seed, in clear air and with dust in the air.
struct MineWithAndWithoutDust {
  static WorldParams Mine() {
    WorldParams wp;
    wp.environment.path = kRoot + "/models/worlds/mine_drift.xml";
    wp.vehicle.path = kRoot + "/models/vehicles/m100.yaml";
    return wp;
  }
  static ObscurantParams OnlyDust() {
    ObscurantParams p;
    p.dust.enabled = true;
    return p;
  }
  MineWithAndWithoutDust(const CameraRig& rig, std::uint64_t seed)
      : spec(LoadVehicleSpec(Mine().vehicle.path)),
        w_clean(Mine(), spec),
        w_dust(Mine(), spec),
        clean(w_clean, rig, ObscurantParams{}, materials, RenderParams{}, seed),
        dust(w_dust, rig, OnlyDust(), materials, RenderParams{}, seed) {
    const double spin = 0.8 * spec.mass_kg * kGravity_m_s2 / 4.0;
    rotors = {spin, spin, spin, spin};
  }
  void Step(int steps) {
    for (int s = 0; s < steps; ++s) w_clean.Step(rotors), w_dust.Step(rotors);
  }
  VehicleSpec spec;
  ThermalMaterialTable materials;
  World w_clean, w_dust;
  CameraSystem clean, dust;
  RotorThrusts rotors{};
};

// In the dark mine, lit only by the LED: dust adds many small, strong
// gradients to the visible image, at positions that change from frame to
// frame; the thermal image stays within twice its temporal noise.
TEST(Dust, TransientSpecklesInTheVisibleImageNearlyNothingInTheThermal) {
  const CameraRig rig;  // the Chameleon 3 and the Tau 2 at full resolution
  MineWithAndWithoutDust mine(rig, 9);
  auto gradient = [](const Image& img) {
    const cv::Mat m(img.height, img.width, CV_8U, const_cast<std::uint8_t*>(img.data.data()));
    cv::Mat gx, gy, mag;
    cv::Sobel(m, gx, CV_32F, 1, 0);
    cv::Sobel(m, gy, CV_32F, 0, 1);
    cv::magnitude(gx, gy, mag);
    return mag;
  };
  // The dark region: where the clean image is dark.  "Strong": above the
  // 99.9th percentile of the clean image's gradients there (what the sensor
  // noise of the dark image reaches).
  float threshold = 0.0f;
  cv::Mat dark;
  {
    mine.Step(2000);
    const Image img = mine.clean.CaptureVisible(mine.w_clean).image;
    const cv::Mat m(img.height, img.width, CV_8U, const_cast<std::uint8_t*>(img.data.data()));
    cv::Mat smooth;
    cv::blur(m, smooth, cv::Size(15, 15));
    dark = smooth < 40;
    std::vector<float> values;
    const cv::Mat g = gradient(img);
    for (int y = 0; y < g.rows; ++y)
      for (int x = 0; x < g.cols; ++x)
        if (dark.at<unsigned char>(y, x)) values.push_back(g.at<float>(y, x));
    ASSERT_GT(values.size(), 10000u);  // a large dark region
    std::nth_element(values.begin(), values.begin() + static_cast<long>(0.999 * values.size()), values.end());
    threshold = values[static_cast<std::size_t>(0.999 * values.size())];
    mine.dust.CaptureVisible(mine.w_dust);
  }
  auto strong_gradients = [&](const Image& img) { return cv::Mat((gradient(img) > threshold) & dark); };
  cv::Mat previous;
  int dust_sum = 0, clean_sum = 0, visible_label_sum = 0, thermal_label_sum = 0;
  double overlap_sum = 0.0;
  int pairs = 0;
  for (int k = 0; k < 6; ++k) {
    mine.Step(50);  // 50 ms apart
    const CameraFrame vc = mine.clean.CaptureVisible(mine.w_clean), vd = mine.dust.CaptureVisible(mine.w_dust);
    const cv::Mat sc = strong_gradients(vc.image), sd = strong_gradients(vd.image);
    const cv::Mat dust_only = sd & ~sc;
    const int n_clean = cv::countNonZero(sc), n_dust = cv::countNonZero(dust_only);
    EXPECT_GT(n_dust, 100) << k;  // dust in every frame...
    dust_sum += n_dust;
    clean_sum += n_clean;
    if (!previous.empty()) {
      const double inter = cv::countNonZero(previous & dust_only);
      const double uni = cv::countNonZero(previous | dust_only);
      overlap_sum += inter / uni;
      ++pairs;
    }
    previous = dust_only;

    const CameraFrame tc = mine.clean.CaptureThermal(mine.w_clean), td = mine.dust.CaptureThermal(mine.w_dust);
    const cv::Mat a(tc.image.height, tc.image.width, CV_16U, const_cast<std::uint8_t*>(tc.image.data.data()));
    const cv::Mat b(td.image.height, td.image.width, CV_16U, const_cast<std::uint8_t*>(td.image.data.data()));
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    diff.convertTo(diff, CV_32F);
    const double sigma = rig.thermal.netd_K * rig.thermal.counts_per_K;
    // The grains in view of both cameras (they look the same way) change
    // the thermal image nowhere by more than twice its temporal noise, so
    // its dust label (5 σ) stays empty while the visible one is not.
    const int visible_labelled = cv::countNonZero(vd.dust_label);
    EXPECT_GT(visible_labelled, 100) << k;
    visible_label_sum += visible_labelled;
    thermal_label_sum += cv::countNonZero(td.dust_label);
    double max_diff;
    cv::minMaxLoc(diff, nullptr, &max_diff);
    EXPECT_LE(max_diff, 2.0 * sigma) << k;
    if (k == 5)
      std::printf("visible: %d dust gradient pixels (clean %d), %d dust pixels; thermal max |dust - clean| "
                  "%.1f counts (NETD %.1f counts)\n", n_dust, n_clean, visible_labelled, max_diff, sigma);
  }
  // ...many more strong gradients than the clean image's noise makes.
  EXPECT_GT(dust_sum, 3 * clean_sum) << dust_sum << " vs " << clean_sum;
  EXPECT_EQ(thermal_label_sum, 0);
  std::printf("over 6 frames: %d dust gradient pixels (clean %d); dust pixels: visible %d, thermal %d\n", dust_sum,
              clean_sum, visible_label_sum, thermal_label_sum);
  const double mean_overlap = overlap_sum / pairs;
  EXPECT_LT(mean_overlap, 0.2);  // speckles do not stay where they were
  std::printf("mean frame-to-frame overlap of dust gradients %.3f\n", mean_overlap);
}

// The dust-free twin of a dusty frame is the frame the same sensor gives
// without the grains.  With the auto exposure held at its limit (a rig whose
// exposure and gain top out below what the dark mine asks for), a system
// with the same seed and no dust has the same exposure and noise draws, so
// the twin must equal its frame byte for byte; the dusty frame differs from
// its twin on every pixel its dust label marks.  Without the request, no twin.
TEST(Dust, TheDustFreeTwinIsTheFrameWithoutTheGrains) {
  CameraRig rig;
  rig.visible.exposure_max = 1.0;
  rig.visible.gain_max = 2.0;
  MineWithAndWithoutDust mine(rig, 4);
  mine.Step(2000);
  EXPECT_TRUE(mine.dust.CaptureVisible(mine.w_dust).dust_free.data.empty());
  mine.clean.CaptureVisible(mine.w_clean);
  mine.dust.set_dust_free_twins(true);
  int thermal_changed = 0;  // frames where the nearly transparent grains change a count
  for (int k = 0; k < 3; ++k) {
    mine.Step(50);
    const CameraFrame vc = mine.clean.CaptureVisible(mine.w_clean), vd = mine.dust.CaptureVisible(mine.w_dust);
    ASSERT_EQ(mine.clean.visible()->exposure_gain(), mine.dust.visible()->exposure_gain()) << "exposure not at its limit";
    ASSERT_EQ(vd.dust_free.data.size(), vc.image.data.size());
    EXPECT_TRUE(vd.dust_free.data == vc.image.data) << k;
    EXPECT_EQ(vd.dust_free.t_ns, vd.image.t_ns);
    const cv::Mat dusty_image(vd.image.height, vd.image.width, CV_8U, const_cast<std::uint8_t*>(vd.image.data.data()));
    const cv::Mat twin(vd.image.height, vd.image.width, CV_8U, const_cast<std::uint8_t*>(vd.dust_free.data.data()));
    const cv::Mat same_on_label = (dusty_image == twin) & vd.dust_label;
    const int labelled = cv::countNonZero(vd.dust_label);
    std::printf("frame %d: %d dust pixels\n", k, labelled);
    EXPECT_GT(labelled, 100) << k;
    EXPECT_EQ(cv::countNonZero(same_on_label), 0) << k << ": of " << labelled << " dust pixels";

    const CameraFrame tc = mine.clean.CaptureThermal(mine.w_clean), td = mine.dust.CaptureThermal(mine.w_dust);
    EXPECT_TRUE(td.dust_free.data == tc.image.data) << k;
    thermal_changed += !(td.dust_free.data == td.image.data);
  }
  EXPECT_GT(thermal_changed, 0);
}

}  // namespace
}  // namespace murk::sim
