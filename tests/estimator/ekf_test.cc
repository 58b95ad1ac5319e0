// The whole filter on a synthetic flight: a camera in front of a textured
// wall, exact IMU samples (plus the configured noise), images rendered by
// ray casting.  No simulator: this isolates the filter's own behaviour.
#include "estimator/ekf.h"
#include "models/camera_rig.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <random>

#include "models/geometry.h"
#include "jacobian_check.h"

namespace murk::estimator {
namespace {

constexpr double kWallX = 4.0;  // the wall: the plane x = 4 m, facing −x

struct Pose {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
};

// A smooth flight that starts after 1 s at rest: sinusoids in position and
// attitude, their frequencies scaled by `agility`.
Pose TrueAt(double t, double agility = 1.0) {
  const double s = agility * std::max(0.0, t - 1.0);
  Pose x;
  x.p = Eigen::Vector3d(0.0, 0.0, 1.0) +
        Eigen::Vector3d(0.4 * (1 - std::cos(0.8 * s)), 0.6 * (1 - std::cos(0.6 * s)), 0.3 * (1 - std::cos(1.1 * s)));
  const Eigen::Vector3d rpy(0.05 * std::sin(0.9 * s), 0.04 * std::sin(0.7 * s), 0.15 * std::sin(0.5 * s));
  x.R = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
  return x;
}

ImuSample ImuAt(double t, std::mt19937_64& rng, const ImuNoiseParams& noise, double agility = 1.0) {
  const double h = 1e-4;
  const Pose a = TrueAt(t - h, agility), b = TrueAt(t, agility), c = TrueAt(t + h, agility);
  ImuSample m;
  m.t_ns = ToNanoseconds(t);
  m.omega_B = LogQ(Eigen::Quaterniond(a.R.transpose() * c.R)) / (2 * h);
  const Eigen::Vector3d acc = (a.p - 2 * b.p + c.p) / (h * h);
  m.f_B = b.R.transpose() * (acc + Eigen::Vector3d(0, 0, kGravity_m_s2));
  std::normal_distribution<double> n(0.0, 1.0);
  const double dt = 1.0 / noise.rate_hz;
  for (int i = 0; i < 3; ++i) {
    m.omega_B(i) += noise.gyro_noise_density_rad_s_rthz / std::sqrt(dt) * n(rng);
    m.f_B(i) += noise.accel_noise_density_m_s2_rthz / std::sqrt(dt) * n(rng);
  }
  return m;
}

// Visible: 8-bit gray levels with 1.5 levels of noise.  Thermal: raw 14-bit
// counts, a weak contrast (±30 counts, about ±1 K) on 8000 with 1.5 counts
// of temporal noise.
class WallCamera {
 public:
  WallCamera(const CameraIntrinsics& k, const CameraMount& mount, bool thermal)
      : model_(k), T_B_C_(mount.T_B_C()), thermal_(thermal) {
    cv::Mat noise(600, 600, CV_32F);
    cv::RNG rng(3);
    rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
    cv::GaussianBlur(noise, texture_, cv::Size(0, 0), 2.5);
    cv::normalize(texture_, texture_, 20.0, 235.0, cv::NORM_MINMAX);
  }
  Image Render(double t, double agility = 1.0) {
    const Pose x = TrueAt(t, agility);
    const Eigen::Matrix3d R_W_C = x.R * T_B_C_.linear();
    const Eigen::Vector3d o = x.p + x.R * T_B_C_.translation();
    const auto& k = model_.intrinsics();
    Image im;
    im.t_ns = ToNanoseconds(t);
    im.camera = thermal_ ? CameraId::kThermal : CameraId::kVisible;
    im.width = k.width;
    im.height = k.height;
    if (thermal_) {
      im.format = Image::Format::kMono16;
      im.bit_depth = 14;
    }
    im.data.resize(static_cast<std::size_t>(k.width * k.height * (thermal_ ? 2 : 1)));
    std::normal_distribution<float> noise(0.0f, 1.5f);
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) {
        const Eigen::Vector3d d = R_W_C * model_.Unproject(Eigen::Vector2d(u, v));
        const double s = (kWallX - o.x()) / d.x();
        const Eigen::Vector3d hit = o + s * d;
        // 1 texel = 1 cm, the texture centred on the origin and repeated.
        const double tu = std::fmod(hit.y() * 100.0 + 3000.0, 600.0), tv = std::fmod(-hit.z() * 100.0 + 3000.0, 600.0);
        const int iu = static_cast<int>(tu), iv = static_cast<int>(tv);
        const float fu = static_cast<float>(tu - iu), fv = static_cast<float>(tv - iv);
        const int iu1 = (iu + 1) % 600, iv1 = (iv + 1) % 600;
        const float val = (1 - fv) * ((1 - fu) * texture_.at<float>(iv, iu) + fu * texture_.at<float>(iv, iu1)) +
                          fv * ((1 - fu) * texture_.at<float>(iv1, iu) + fu * texture_.at<float>(iv1, iu1));
        const std::size_t i = static_cast<std::size_t>(v * k.width + u);
        if (thermal_)
          reinterpret_cast<std::uint16_t*>(im.data.data())[i] =
              static_cast<std::uint16_t>(std::lround(8000.0f + 0.28f * (val - 127.5f) + noise(rng_)));
        else
          im.data[i] = static_cast<std::uint8_t>(std::clamp(std::lround(val + noise(rng_)), 0L, 255L));
      }
    return im;
  }

 private:
  CameraModel model_;
  Eigen::Isometry3d T_B_C_;
  cv::Mat texture_;
  bool thermal_;
  std::mt19937_64 rng_{5};
};

struct FlightOptions {
  bool thermal{false};
  double duration_s{12.0};
  double delivery_delay_s{0.0};  // an image reaches the filter this long after its exposure ...
  double stamp_offset_s{0.0};    // ... stamped this late (the camera's true time offset)
  double agility{1.0};           // TrueAt's frequency scale
  std::function<void(EkfParams&, CameraRig&)> configure;     // before the filter is built
  std::function<void(Ekf&, const ImuSample&)> after_imu;  // after each AddImu
};

struct FlightResult {
  double final_error_m{0.0};
  double rms_error_m{0.0};  // of the reports after 2 s
  double nees_mean{0.0};
  int tracked_min_after_start{1000};
  int frames{0};            // delivered to the filter
  int skipped{0};           // logged as older than the filter
  bool diverged{false};
  std::vector<Odometry> reports;    // each processed frame's
  std::vector<Odometry> estimates;  // Estimate() after each IMU sample, once initialised
  std::vector<FilterEvent> events;
  FilterState final_state;
  Eigen::MatrixXd final_covariance;
  std::vector<TrackRecord> tracks;
  int inserted{0};
};

FlightOptions Options(bool thermal, double duration_s, double delivery_delay_s = 0.0) {
  FlightOptions o;
  o.thermal = thermal;
  o.duration_s = duration_s;
  o.delivery_delay_s = delivery_delay_s;
  return o;
}

FlightResult Fly(std::uint64_t seed, const FlightOptions& o) {
  const bool thermal = o.thermal;
  CameraRig rig;
  const CameraIntrinsics k{320, 240, 250.0, 250.0, 159.5, 119.5, -0.05, 0.01, 0.0, 0.0};
  const CameraMount mount{{0.14, 0.03, -0.06}, {0.0, 0.15, 0.0}, 0.0};
  rig.visible.intrinsics = rig.thermal.intrinsics = k;
  rig.visible.mount = rig.thermal.mount = mount;
  rig.visible.enabled = !thermal;
  rig.thermal.enabled = thermal;
  const double rate_hz = thermal ? 30.0 : 20.0;
  ImuNoiseParams imu;
  EkfParams params;
  params.visible.intensity_sigma = 5.0;
  if (o.configure) o.configure(params, rig);
  EntropyMaskConfig mask;
  mask.enabled = false;  // a uniform texture: every region alike (the mask picks above the mean)
  CornerParams corners;
  const Pose start = TrueAt(0.0);
  Ekf ekf(params, rig, imu, mask, corners, start.p, 0.0);
  WallCamera camera(k, mount, thermal);
  std::mt19937_64 rng(seed);
  FlightResult r;
  double nees_sum = 0.0, se_sum = 0.0;
  int nees_n = 0, se_n = 0;
  int frame = 0;
  for (int i = 0; i <= static_cast<int>(o.duration_s * 200); ++i) {
    const double t = i / 200.0;
    // Frames exposed up to this IMU tick (less the delivery delay) arrive
    // before it (any rate: 30 Hz frames fall between ticks and wait in the
    // filter's queue).
    while (frame / rate_hz + o.delivery_delay_s <= t + 1e-12) {
      const double t_exposure = frame++ / rate_hz;
      Image im = camera.Render(t_exposure, o.agility);
      im.t_ns = ToNanoseconds(t_exposure + o.stamp_offset_s);
      ekf.AddImage(im);
      ++r.frames;
    }
    const ImuSample sample = ImuAt(t, rng, imu, o.agility);
    ekf.AddImu(sample);
    if (o.after_imu) o.after_imu(ekf, sample);
    if (ekf.initialized()) r.estimates.push_back(ekf.Estimate());
    for (const auto& rep : ekf.TakeReports()) {
      const double tr = ToSeconds(rep.odometry.t_ns);
      const Eigen::Vector3d e = rep.odometry.p_W_B - TrueAt(tr, o.agility).p;
      nees_sum += e.dot(rep.odometry.pose_covariance.topLeftCorner<3, 3>().ldlt().solve(e));
      ++nees_n;
      if (tr > 2.0) {
        r.tracked_min_after_start = std::min(r.tracked_min_after_start, rep.tracked[thermal ? 1 : 0]);
        se_sum += e.squaredNorm();
        ++se_n;
      }
      r.reports.push_back(rep.odometry);
    }
    for (auto& e : ekf.TakeEvents()) {
      r.skipped += e.text.find("skipped") != std::string::npos;
      r.events.push_back(std::move(e));
    }
  }
  r.final_error_m = (ekf.Estimate().p_W_B - TrueAt(ToSeconds(ekf.Estimate().t_ns), o.agility).p).norm();
  r.rms_error_m = se_n ? std::sqrt(se_sum / se_n) : 0.0;
  r.nees_mean = nees_n ? nees_sum / nees_n : 0.0;
  r.diverged = ekf.diverged();
  r.final_state = ekf.state();
  r.final_covariance = ekf.covariance();
  r.tracks = ekf.TrackRecords();
  r.inserted = ekf.inserted_total(0) + ekf.inserted_total(1);
  return r;
}

class EkfSyntheticWall : public ::testing::TestWithParam<bool> {};

TEST_P(EkfSyntheticWall, TracksAFlightInFrontOfATexturedWall) {
  const FlightResult r = Fly(1, Options(GetParam(), 12.0));
  std::printf("%s: final error %.3f m, NEES %.2f, fewest tracked %d\n", GetParam() ? "thermal" : "visible",
              r.final_error_m, r.nees_mean, r.tracked_min_after_start);
  EXPECT_FALSE(r.diverged);
  EXPECT_LT(r.final_error_m, 0.1);
  EXPECT_GT(r.tracked_min_after_start, 10);
  // Every inserted landmark has one track record, of its own camera; on a
  // well-lit textured wall most are measured for many frames.
  ASSERT_EQ(static_cast<int>(r.tracks.size()), r.inserted);
  std::vector<int> frames;
  for (const TrackRecord& t : r.tracks) {
    EXPECT_EQ(t.camera, GetParam() ? 1 : 0);
    frames.push_back(t.frames);
  }
  std::sort(frames.begin(), frames.end());
  std::printf("  %zu tracks, median %d frames\n", frames.size(), frames[frames.size() / 2]);
  EXPECT_GT(frames[frames.size() / 2], 20);
}

INSTANTIATE_TEST_SUITE_P(Cameras, EkfSyntheticWall, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "Thermal" : "Visible"; });

// A static start: the mean specific force f̄ = R_W_Bᵀ·g_up + b_a fixes the
// tilt only together with the accelerometer bias across g_up.  The prior
// must say so: the specific force it predicts, f(δ) = f̂ + R̂ᵀ·[g_up]×·δθ +
// δb_a (checked against finite differences), is known to the mean's noise
// σ_a/√T although the tilt alone is uncertain by σ_b/g, and the true start
// lies inside it.
TEST(EkfStaticStart, TiltAndAccelerometerBiasAreCorrelatedAsTheRestingSpecificForceDemands) {
  CameraRig rig;
  rig.thermal.enabled = false;
  ImuNoiseParams imu;
  EntropyMaskConfig mask;
  const EkfParams params;
  const Eigen::Vector3d p0(0.0, 0.0, 0.3);
  Ekf ekf(params, rig, imu, mask, CornerParams{}, p0, 0.0);
  const Eigen::Matrix3d R_true =
      (Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.08, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Eigen::Vector3d b_true(0.015, -0.012, 0.02);
  const Eigen::Vector3d g_up(0.0, 0.0, kGravity_m_s2);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const double dt = 1.0 / imu.rate_hz;
  for (int i = 0; !ekf.initialized(); ++i) {
    ImuSample m;
    m.t_ns = ToNanoseconds(i * dt);
    m.f_B = R_true.transpose() * g_up + b_true;
    for (int j = 0; j < 3; ++j) {
      m.f_B(j) += imu.accel_noise_density_m_s2_rthz / std::sqrt(dt) * n(rng);
      m.omega_B(j) = imu.gyro_noise_density_rad_s_rthz / std::sqrt(dt) * n(rng);
    }
    ekf.AddImu(m);
  }
  const FilterState& x = ekf.state();
  const Eigen::MatrixXd& P = ekf.covariance();
  const Eigen::Matrix3d R_hat = x.q_W_B.toRotationMatrix();
  const Eigen::Vector3d f_hat = R_hat.transpose() * g_up + x.b_a;
  EXPECT_NEAR((f_hat - (R_true.transpose() * g_up + b_true)).norm(), 0.0, 0.005) << "the estimate explains f̄";

  // J over (δθ, δb_a), the error coordinates kTheta..kTheta+2 and kBa..kBa+2.
  Eigen::Matrix<double, 3, 6> J;
  J << R_hat.transpose() * Skew(g_up), Eigen::Matrix3d::Identity();
  testing::ExpectJacobianMatchesFiniteDifference(
      "specific force at rest",
      [&](const Eigen::VectorXd& d) {
        Eigen::VectorXd dx = Eigen::VectorXd::Zero(P.rows());
        dx.segment<3>(kTheta) = d.head<3>();
        dx.segment<3>(kBa) = d.tail<3>();
        const FilterState y = BoxPlus(x, dx);
        return Eigen::VectorXd(y.q_W_B.toRotationMatrix().transpose() * g_up + y.b_a - f_hat);
      },
      J);
  Eigen::Matrix<double, 6, 6> P6;
  P6 << P.block<3, 3>(kTheta, kTheta), P.block<3, 3>(kTheta, kBa), P.block<3, 3>(kBa, kTheta), P.block<3, 3>(kBa, kBa);
  const double sigma_f = std::sqrt((J * P6 * J.transpose()).diagonal().maxCoeff());
  const double sigma_n = imu.accel_noise_density_m_s2_rthz / std::sqrt(params.init_duration_s);
  const double sigma_tilt = std::sqrt(P(kTheta, kTheta));
  std::printf("predicted specific force sigma %.4f m/s² (mean's noise %.4f), tilt sigma %.2f mrad\n", sigma_f, sigma_n,
              1e3 * sigma_tilt);
  EXPECT_LE(sigma_f, 2.0 * sigma_n);
  EXPECT_GE(sigma_tilt * kGravity_m_s2, 0.9 * params.initial_accel_bias_sigma);

  Eigen::Matrix<double, 6, 1> e;
  e << LogQ(Eigen::Quaterniond(R_true * R_hat.transpose())), b_true - x.b_a;
  const double d2 = e.dot(P6.ldlt().solve(e));
  std::printf("true start: %.2f mrad tilt error, Mahalanobis² %.2f\n", 1e3 * e.head<2>().norm(), d2);
  EXPECT_LE(d2, 16.8) << "χ²(6) at 99 %";
}

}  // namespace
}  // namespace murk::estimator

namespace murk::estimator {
namespace {

// Both cameras on the wall; the visible camera drops out from 4 s to 8 s
// (no frames) and the thermal camera freezes for an FFC at 5 s (0.4 s of
// repeated, flagged frames).  The filter must suspend, drop and take back
// the cameras and keep its estimate.
TEST(EkfFaults, VisibleDropoutAndThermalFfcAreSurvived) {
  CameraRig rig;
  const CameraIntrinsics k{320, 240, 250.0, 250.0, 159.5, 119.5, -0.05, 0.01, 0.0, 0.0};
  rig.visible.intrinsics = rig.thermal.intrinsics = k;
  rig.visible.mount = CameraMount{{0.14, 0.03, -0.06}, {0.0, 0.15, 0.0}, 0.0};
  rig.thermal.mount = CameraMount{{0.14, -0.03, -0.06}, {0.0, 0.15, 0.0}, 0.0};
  ImuNoiseParams imu;
  EkfParams params;
  params.visible.intensity_sigma = 5.0;
  params.max_landmarks = 30;
  EntropyMaskConfig mask;
  mask.enabled = false;
  const Pose start = TrueAt(0.0);
  Ekf ekf(params, rig, imu, mask, CornerParams{}, start.p, 0.0);
  WallCamera visible(k, rig.visible.mount, false), thermal(k, rig.thermal.mount, true);
  std::mt19937_64 rng(3);
  int fv = 0, ft = 0;
  Image frozen;
  std::vector<std::string> events;
  int visible_tracked_after = 0, thermal_suspended = 0;
  for (int i = 0; i <= 12 * 200; ++i) {
    const double t = i / 200.0;
    while (fv / 20.0 <= t + 1e-12) {
      const double tv = fv++ / 20.0;
      if (tv < 4.0 || tv >= 8.0) ekf.AddImage(visible.Render(tv));
    }
    while (ft / 30.0 <= t + 1e-12) {
      const double tt = ft++ / 30.0;
      Image im = thermal.Render(tt);
      if (tt >= 5.0 && tt < 5.4) {  // the FFC repeats the last frame, flagged
        frozen.t_ns = im.t_ns;
        frozen.frozen = true;
        im = frozen;
      } else {
        frozen = im;
      }
      ekf.AddImage(im);
    }
    ekf.AddImu(ImuAt(t, rng, imu));
    for (const auto& rep : ekf.TakeReports()) {
      if (rep.camera == CameraId::kThermal && rep.suspended) ++thermal_suspended;
      if (rep.camera == CameraId::kVisible && ToSeconds(rep.odometry.t_ns) > 9.0)
        visible_tracked_after = std::max(visible_tracked_after, rep.tracked[0]);
    }
    for (const auto& e : ekf.TakeEvents()) events.push_back(e.text);
  }
  auto logged = [&](const std::string& text) {
    for (const auto& e : events)
      if (e.find(text) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(logged("visible: no usable frame")) << "the dropout was not noticed";
  EXPECT_TRUE(logged("visible: frames again after a dropout"));
  EXPECT_TRUE(logged("thermal: frozen frame, updates suspended"));
  EXPECT_TRUE(logged("thermal: frames move again, updates resumed"));
  EXPECT_GE(thermal_suspended, 10);  // 0.4 s at 30 Hz
  EXPECT_GT(visible_tracked_after, 5) << "the visible camera was not taken back";
  EXPECT_FALSE(ekf.diverged());
  EXPECT_LT((ekf.Estimate().p_W_B - TrueAt(12.0).p).norm(), 0.1);
}

}  // namespace
}  // namespace murk::estimator

namespace murk::estimator {
namespace {

// Lost tracks: frames whose content is new every frame give corners that
// are inserted and never survive, which the filter must call divergence,
// reset and log; frames with nothing to see (flat, noise only) insert
// nothing and are not a divergence.
std::vector<std::string> EventsOn(const std::function<void(cv::Mat&, cv::RNG&)>& fill) {
  CameraRig rig;
  const CameraIntrinsics k{320, 240, 250.0, 250.0, 159.5, 119.5, 0.0, 0.0, 0.0, 0.0};
  rig.visible.intrinsics = rig.thermal.intrinsics = k;
  rig.thermal.enabled = false;
  ImuNoiseParams imu;
  EntropyMaskConfig mask;
  mask.enabled = false;
  const Pose start = TrueAt(0.0);
  Ekf ekf(EkfParams{}, rig, imu, mask, CornerParams{}, start.p, 0.0);
  std::mt19937_64 rng(4);
  cv::RNG pixels(9);
  std::vector<std::string> events;
  int frame = 0;
  for (int i = 0; i <= 5 * 200; ++i) {
    const double t = i / 200.0;
    while (frame / 20.0 <= t + 1e-12) {
      Image im;
      im.t_ns = ToNanoseconds(frame++ / 20.0);
      im.camera = CameraId::kVisible;
      im.width = k.width;
      im.height = k.height;
      im.data.resize(static_cast<std::size_t>(k.width * k.height));
      cv::Mat m(k.height, k.width, CV_8U, im.data.data());
      fill(m, pixels);
      ekf.AddImage(im);
    }
    ekf.AddImu(ImuAt(t, rng, imu));
    ekf.TakeReports();
    for (const auto& e : ekf.TakeEvents()) events.push_back(e.text);
  }
  return events;
}

int Count(const std::vector<std::string>& events, const std::string& text) {
  return static_cast<int>(std::count_if(events.begin(), events.end(),
                                        [&](const std::string& e) { return e.find(text) != std::string::npos; }));
}

TEST(EkfDivergence, LandmarksThatNeverSurviveAreDivergenceNothingToSeeIsNot) {
  const auto lost = EventsOn([](cv::Mat& m, cv::RNG& r) { r.fill(m, cv::RNG::UNIFORM, 0, 256); });
  EXPECT_GE(Count(lost, "established landmarks"), 2) << "a new random frame every 50 ms for 4 s";
  const auto dark = EventsOn([](cv::Mat& m, cv::RNG& r) {
    r.fill(m, cv::RNG::NORMAL, 12, 1.5);  // a dark, flat frame: noise only
  });
  EXPECT_EQ(Count(dark, "divergence"), 0);
}

}  // namespace
}  // namespace murk::estimator

namespace murk::estimator {
namespace {

// Late images: delivered 20 ms after their exposure, behind IMU samples
// later than it.  The lagged core (max_image_delay_s 30 ms) uses every one;
// a core at the IMU's time (max_core_lag_s 0) has passed every one and
// skips it.
TEST(EkfLaggedCore, AnImageDelivered20MsAfterItsExposureIsUsedNotSkipped) {
  FlightOptions late = Options(false, 6.0, 0.02);
  const FlightResult r = Fly(1, late);
  std::printf("20 ms late images, lag 30 ms: %d frames, %d reports, %d skipped, final error %.3f m\n", r.frames,
              static_cast<int>(r.reports.size()), r.skipped, r.final_error_m);
  EXPECT_EQ(r.skipped, 0);
  // Every frame after the static start (1 s) is processed but the last ones
  // the core has not reached yet (exposed in the last 30 ms).
  EXPECT_GE(static_cast<int>(r.reports.size()), r.frames - 20 - 1);
  EXPECT_FALSE(r.diverged);
  EXPECT_LT(r.final_error_m, 0.1);
  EXPECT_GT(r.tracked_min_after_start, 10);

  late.configure = [](EkfParams& p, CameraRig&) { p.max_core_lag_s = 0.0; };
  const FlightResult unlagged = Fly(1, late);
  EXPECT_GT(unlagged.skipped, 80) << "without the lag, late images are lost";
  EXPECT_TRUE(unlagged.reports.empty());
}

// Estimate() at the latest IMU time t is the core (state() at core_t_ns())
// propagated, mean only, through the samples after it, each interval with
// the mean of its two samples: the same steps bit for bit.  (The time
// offset fixed at 0: the lag is then max_image_delay_s throughout.)
TEST(EkfLaggedCore, EstimateIsTheCorePropagatedToTheLatestSample) {
  std::vector<ImuSample> samples;
  int checked = 0;
  FlightOptions o = Options(false, 4.0);
  o.configure = [](EkfParams& p, CameraRig&) { p.visible.estimate_time_offset = false; };
  o.after_imu = [&](const Ekf& ekf, const ImuSample& s) {
    samples.push_back(s);
    if (!ekf.initialized() || samples.size() % 37 != 0) return;
    const std::int64_t lag_ns = s.t_ns - ekf.core_t_ns();
    EXPECT_LE(lag_ns, ToNanoseconds(0.03));
    EXPECT_GT(lag_ns, ToNanoseconds(0.03 - 0.005));  // one IMU interval at most short of the lag
    std::size_t i = samples.size() - 1;
    while (samples[i].t_ns > ekf.core_t_ns()) --i;
    ASSERT_EQ(samples[i].t_ns, ekf.core_t_ns()) << "the core stops on samples";
    FilterState x = ekf.state();
    for (; i + 1 < samples.size(); ++i) {
      const ImuSample& a = samples[i];
      const ImuSample& b = samples[i + 1];
      x = Propagate(x, 0.5 * (b.omega_B + a.omega_B), 0.5 * (b.f_B + a.f_B), ToSeconds(b.t_ns - a.t_ns));
    }
    const Odometry e = ekf.Estimate();
    EXPECT_EQ(e.t_ns, s.t_ns);
    EXPECT_EQ((e.p_W_B - x.p_W).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((e.v_W - x.v_W).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((e.q_W_B.coeffs() - x.q_W_B.coeffs()).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((e.omega_B - (s.omega_B - x.b_g)).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((e.pose_covariance.topLeftCorner<3, 3>() - ekf.covariance().topLeftCorner<3, 3>()).norm(), 0.0);
    ++checked;
  };
  Fly(2, o);
  EXPECT_GT(checked, 15);
}

// Images on time: the lag changes when the core processes a frame, not
// what it computes — every frame's report is bit for bit the unlagged
// filter's — and Estimate() differs from the unlagged one only by the
// updates of the frames exposed within the last 30 ms, which it has not
// taken yet: at most one frame of 20 Hz, a correction of the order of the
// position σ (a few mm here; measured 2.5 mm), bounded at 1 cm.
TEST(EkfLaggedCore, WithImagesOnTimeTheLagOnlyDelaysTheUpdates) {
  // The time offset fixed in both: with it estimated, this gentle flight
  // lets t̂_d wander by a few ms, and lag 0 would skip every frame whose
  // estimated exposure falls behind the core.
  FlightOptions o = Options(false, 8.0);
  o.configure = [](EkfParams& p, CameraRig&) { p.visible.estimate_time_offset = false; };
  const FlightResult lagged = Fly(3, o);
  o.configure = [](EkfParams& p, CameraRig&) {
    p.visible.estimate_time_offset = false;
    p.max_core_lag_s = 0.0;
  };
  const FlightResult unlagged = Fly(3, o);
  ASSERT_GE(unlagged.reports.size(), lagged.reports.size());
  EXPECT_LE(unlagged.reports.size() - lagged.reports.size(), 1u);
  for (std::size_t i = 0; i < lagged.reports.size(); ++i) {
    ASSERT_EQ(lagged.reports[i].t_ns, unlagged.reports[i].t_ns);
    ASSERT_EQ((lagged.reports[i].p_W_B - unlagged.reports[i].p_W_B).norm(), 0.0) << "frame " << i;
    ASSERT_EQ((lagged.reports[i].pose_covariance - unlagged.reports[i].pose_covariance).norm(), 0.0);
  }
  ASSERT_EQ(lagged.estimates.size(), unlagged.estimates.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < lagged.estimates.size(); ++i) {
    EXPECT_EQ(lagged.estimates[i].t_ns, unlagged.estimates[i].t_ns);
    worst = std::max(worst, (lagged.estimates[i].p_W_B - unlagged.estimates[i].p_W_B).norm());
  }
  std::printf("lagged against unlagged Estimate(): at most %.2f mm apart; final errors %.4f, %.4f m\n", 1e3 * worst,
              lagged.final_error_m, unlagged.final_error_m);
  EXPECT_LT(worst, 0.01);
}

}  // namespace
}  // namespace murk::estimator

namespace murk::estimator {
namespace {

// The visible camera's images are stamped 15 ms after their exposure (and
// delivered then); the rig says 0.  The filter estimates the offset from
// the landmarks' pixel velocity and must end within 2 ms of 15 ms, and
// track about as well as a filter told the true offset.  The wall flight at
// three times its frequencies: its gentle 1× motion observes the offset
// only weakly.
TEST(EkfTimeOffset, AFifteenMillisecondOffsetIsEstimatedFromABeliefOfZero) {
  FlightOptions o = Options(false, 12.0, 0.015);
  o.stamp_offset_s = 0.015;
  o.agility = 3.0;
  o.configure = [](EkfParams& p, CameraRig&) { p.visible.estimate_time_offset = true; };
  std::vector<std::pair<double, double>> trace;  // (t, t̂_d)
  o.after_imu = [&](Ekf& ekf, const ImuSample& s) {
    if (ekf.initialized() && s.t_ns % ToNanoseconds(2.0) == 0)
      trace.emplace_back(ToSeconds(s.t_ns), ekf.state().cameras[0].time_offset_s);
  };
  const FlightResult estimated = Fly(1, o);
  o.after_imu = nullptr;
  o.configure = [](EkfParams& p, CameraRig& rig) {
    p.visible.estimate_time_offset = true;
    rig.visible.mount.time_offset_s = 0.015;
  };
  const FlightResult known = Fly(1, o);
  o.configure = [](EkfParams& p, CameraRig&) { p.visible.estimate_time_offset = false; };
  const FlightResult ignored = Fly(1, o);
  const double t_d = estimated.final_state.cameras[0].time_offset_s;
  std::printf("time offset estimate (believed 0, true 15 ms):");
  for (const auto& [t, v] : trace) std::printf(" %.0f s %.2f ms,", t, 1e3 * v);
  std::printf("\nfinal %.2f ± %.2f ms (told 15 ms: %.2f ms); RMS position error after 2 s: estimated %.4f m, known %.4f m, "
              "ignored (fixed at 0) %.4f m; final error %.4f, %.4f, %.4f m\n",
              1e3 * t_d, 1e3 * std::sqrt(estimated.final_covariance(TimeOffsetIndex(0), TimeOffsetIndex(0))), 1e3 * known.final_state.cameras[0].time_offset_s, estimated.rms_error_m, known.rms_error_m, ignored.rms_error_m, estimated.final_error_m,
              known.final_error_m, ignored.final_error_m);
  EXPECT_NEAR(t_d, 0.015, 0.002);
  EXPECT_FALSE(estimated.diverged);
  EXPECT_EQ(estimated.skipped, 0);
  // The offset's transient costs at most a few mm of RMS over the flight.
  EXPECT_LT(estimated.rms_error_m, 1.5 * known.rms_error_m + 0.005);
  EXPECT_LT(estimated.final_error_m, 0.05);
}

// A camera that stamps its images 45 ms late (delivered at the stamp), the
// rig believing 0 with a prior σ of 30 ms (murk replay's for data murk did
// not record).  The core's lag follows t̂_d + 3σ (Ekf::CoreLagS), so no
// image is skipped although each arrives 45 ms after its exposure, beyond
// max_image_delay_s; the offset is found within 3 ms.  With the lag capped
// at max_image_delay_s (the fixed lag of before: max_core_lag_s 30 ms)
// images are skipped once t̂_d passes it, and counted.
TEST(EkfTimeOffset, AFortyFiveMillisecondLateCameraIsUsedWholeAndItsOffsetFound) {
  FlightOptions o = Options(false, 10.0, 0.045);
  o.stamp_offset_s = 0.045;
  o.agility = 3.0;
  double max_lag_s = 0.0, worst_z = 0.0;  // the largest |t̂_d − t_d| / σ_td
  o.configure = [](EkfParams& p, CameraRig&) { p.time_offset_sigma_s = 0.03; };
  o.after_imu = [&](Ekf& ekf, const ImuSample&) {
    max_lag_s = std::max(max_lag_s, ekf.CoreLagS());
    const double sigma = std::sqrt(ekf.covariance()(TimeOffsetIndex(0), TimeOffsetIndex(0)));
    if (ekf.initialized()) worst_z = std::max(worst_z, std::abs(ekf.state().cameras[0].time_offset_s - 0.045) / sigma);
  };
  const FlightResult r = Fly(1, o);
  const double t_d = r.final_state.cameras[0].time_offset_s;
  const double sigma = std::sqrt(r.final_covariance(TimeOffsetIndex(0), TimeOffsetIndex(0)));
  std::printf("45 ms late: %d frames, %d skipped, offset %.2f ± %.2f ms (error at most %.1f sigma), largest lag %.1f ms, "
              "final error %.3f m\n",
              r.frames, r.skipped, 1e3 * t_d, 1e3 * sigma, worst_z, 1e3 * max_lag_s, r.final_error_m);
  EXPECT_EQ(r.skipped, 0);
  EXPECT_NEAR(t_d, 0.045, 0.003);
  EXPECT_GT(max_lag_s, 0.03 + 0.09 - 1e-9);  // the prior's 3σ at the start
  EXPECT_FALSE(r.diverged);
  EXPECT_LT(r.final_error_m, 0.05);

  int counted = -1;
  o.configure = [](EkfParams& p, CameraRig&) {
    p.time_offset_sigma_s = 0.03;
    p.max_core_lag_s = 0.03;
  };
  o.after_imu = [&](Ekf& ekf, const ImuSample&) { counted = ekf.skipped_late(); };
  const FlightResult capped = Fly(1, o);
  std::printf("lag capped at 30 ms: %d skipped\n", capped.skipped);
  EXPECT_GT(capped.skipped, 0);
  EXPECT_EQ(counted, capped.skipped);
}

// In-air re-initialisation: pose and velocity kept, landmarks gone, the
// covariance inflated; the next frames re-seed landmarks and the filter
// tracks again.
TEST(EkfReinitialization, KeepsThePoseDropsTheLandmarksAndTracksAgain) {
  bool done = false;
  Odometry before, after;
  int active_after = -1, tracked_at_end = 0;
  double sigma_after = 0.0, sigma_at_end = 0.0;
  FlightOptions o = Options(false, 8.0);
  o.after_imu = [&](Ekf& ekf, const ImuSample& s) {
    if (!done && s.t_ns == ToNanoseconds(5.0)) {
      before = ekf.Estimate();
      ekf.ReinitializeInAir(s.t_ns);
      after = ekf.Estimate();
      active_after = 0;
      for (const auto& l : ekf.state().landmarks) active_after += l.active;
      sigma_after = ekf.position_sigma_m();
      done = true;
    }
    tracked_at_end = ekf.tracked_last();
    sigma_at_end = ekf.position_sigma_m();
  };
  const FlightResult r = Fly(4, o);
  ASSERT_TRUE(done);
  EXPECT_EQ((after.p_W_B - before.p_W_B).norm(), 0.0);
  EXPECT_EQ((after.v_W - before.v_W).norm(), 0.0);
  EXPECT_EQ(after.q_W_B.angularDistance(before.q_W_B), 0.0);
  EXPECT_EQ(active_after, 0);
  EXPECT_NEAR(sigma_after, 0.3, 1e-12);
  EXPECT_NEAR(std::sqrt(after.velocity_covariance(0, 0)), 0.3, 1e-12);
  int logged = 0;
  for (const auto& e : r.events) logged += e.text.rfind("in-air re-initialisation: ", 0) == 0;
  EXPECT_EQ(logged, 1);
  std::printf("re-initialised at 5 s: %d landmarks tracked at 8 s, position sigma %.3f m, final error %.3f m\n",
              tracked_at_end, sigma_at_end, r.final_error_m);
  EXPECT_GT(tracked_at_end, 10);
  // Position is not observable by robocentric landmarks: its σ stays near
  // the inflated 0.3 m and grows only slowly.
  EXPECT_LT(sigma_at_end, 0.35);
  EXPECT_FALSE(r.diverged);
  EXPECT_LT(r.final_error_m, 0.1);
}

}  // namespace
}  // namespace murk::estimator
