#include "sim/imu_model.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "calibration/sensor_statistics.h"

namespace murk::sim {
namespace {

// Fits σ²(τ) = N²/τ + K²·τ/3 by least squares on the relative residual, each
// point weighted by its number of independent clusters.  Returns (N, K).
Eigen::Vector2d FitWhiteAndRandomWalk(const std::vector<double>& avar, double tau0,
                                      const std::vector<int>& ms, std::size_t samples) {
  Eigen::MatrixXd A(ms.size(), 2);
  Eigen::VectorXd b(ms.size());
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const double tau = ms[i] * tau0;
    const double w = std::sqrt(static_cast<double>(samples) / ms[i]);
    A(i, 0) = w / (tau * avar[i]);
    A(i, 1) = w * tau / (3.0 * avar[i]);
    b(i) = w;
  }
  const Eigen::Vector2d ab = A.colPivHouseholderQr().solve(b);
  return {std::sqrt(ab[0]), std::sqrt(ab[1])};
}

// A long static simulation: the IMU of a vehicle at rest, level (ω = 0,
// f = +g on z), for 8 hours at 200 Hz.  Allan deviation must recover the
// configured noise densities and random walks within 15 %.
TEST(ImuModel, AllanDeviationRecoversConfiguredNoise) {
  ImuNoiseParams p;  // VN-100 defaults
  ImuModel imu(p, 42);
  const double tau0 = 1.0 / p.rate_hz;
  const std::size_t n = static_cast<std::size_t>(8 * 3600 * p.rate_hz);
  std::vector<std::vector<double>> gyro(3, std::vector<double>(n)), accel(3, std::vector<double>(n));
  const Eigen::Vector3d omega = Eigen::Vector3d::Zero(), f(0, 0, kGravity_m_s2);
  for (std::size_t k = 0; k < n; ++k) {
    const ImuSample s = imu.Measure(static_cast<std::int64_t>(k) * 5'000'000, omega, f);
    for (int a = 0; a < 3; ++a) {
      gyro[a][k] = s.omega_B[a];
      accel[a][k] = s.f_B[a];
    }
  }
  std::vector<int> ms;
  for (double m = 1; m < n / 20.0; m *= 1.5) ms.push_back(static_cast<int>(m));
  auto fit = [&](const std::vector<std::vector<double>>& axes) {
    std::vector<double> mean(ms.size(), 0.0);
    for (const auto& x : axes) {
      const std::vector<double> adev = calibration::AllanDeviation(x, tau0, ms);  // the tools' own (murk fidelity)
      for (std::size_t i = 0; i < ms.size(); ++i) mean[i] += adev[i] * adev[i] / 3.0;
    }
    return FitWhiteAndRandomWalk(mean, tau0, ms, n);
  };
  const Eigen::Vector2d g = fit(gyro), a = fit(accel);
  EXPECT_NEAR(g[0] / p.gyro_noise_density_rad_s_rthz, 1.0, 0.15) << g[0];
  EXPECT_NEAR(g[1] / p.gyro_random_walk_rad_s2_rthz, 1.0, 0.15) << g[1];
  EXPECT_NEAR(a[0] / p.accel_noise_density_m_s2_rthz, 1.0, 0.15) << a[0];
  EXPECT_NEAR(a[1] / p.accel_random_walk_m_s3_rthz, 1.0, 0.15) << a[1];
  std::printf("gyro N %.4g (cfg %.4g) K %.4g (cfg %.4g); accel N %.4g (cfg %.4g) K %.4g (cfg %.4g)\n",
              g[0], p.gyro_noise_density_rad_s_rthz, g[1], p.gyro_random_walk_rad_s2_rthz, a[0],
              p.accel_noise_density_m_s2_rthz, a[1], p.accel_random_walk_m_s3_rthz);
}

TEST(ImuModel, SameSeedSameSamplesOtherSeedOthers) {
  ImuNoiseParams p;
  ImuModel a(p, 7), b(p, 7), c(p, 8);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d w(0.1, 0.2, 0.3), f(0, 0, 9.81);
    const ImuSample sa = a.Measure(k, w, f), sb = b.Measure(k, w, f), sc = c.Measure(k, w, f);
    EXPECT_EQ(sa.omega_B, sb.omega_B);
    EXPECT_EQ(sa.f_B, sb.f_B);
    EXPECT_NE(sa.f_B, sc.f_B);
  }
}

TEST(ImuModel, NoNoiseConfiguredMeansExactTruth) {
  ImuNoiseParams p;
  p.gyro_noise_density_rad_s_rthz = p.gyro_random_walk_rad_s2_rthz = 0.0;
  p.accel_noise_density_m_s2_rthz = p.accel_random_walk_m_s3_rthz = 0.0;
  p.gyro_turn_on_bias_rad_s = p.accel_turn_on_bias_m_s2 = 0.0;
  ImuModel imu(p, 1);
  const ImuSample s = imu.Measure(5, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(s.t_ns, 5);
  EXPECT_EQ(s.omega_B, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s.f_B, Eigen::Vector3d(4, 5, 6));
}

TEST(ImuModel, TurnOnBiasHasConfiguredSpread) {
  ImuNoiseParams p;
  p.gyro_turn_on_bias_rad_s = 0.01;
  double sum_sq = 0.0;
  const int runs = 2000;
  for (int seed = 0; seed < runs; ++seed) sum_sq += ImuModel(p, seed).gyro_bias_rad_s().squaredNorm();
  EXPECT_NEAR(std::sqrt(sum_sq / (3.0 * runs)), 0.01, 0.0005);
}

ImuNoiseParams Noiseless() {
  ImuNoiseParams p;
  p.gyro_noise_density_rad_s_rthz = p.gyro_random_walk_rad_s2_rthz = 0.0;
  p.accel_noise_density_m_s2_rthz = p.accel_random_walk_m_s3_rthz = 0.0;
  p.gyro_turn_on_bias_rad_s = p.accel_turn_on_bias_m_s2 = 0.0;
  return p;
}

// Amplitude of the tone at f_hz in x sampled at fs_hz (a DFT bin over a
// whole number of periods).
double ToneAmplitude(const std::vector<double>& x, double f_hz, double fs_hz) {
  double c = 0.0, s = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    const double phase = 2.0 * M_PI * f_hz * static_cast<double>(k) / fs_hz;
    c += x[k] * std::cos(phase);
    s += x[k] * std::sin(phase);
  }
  return 2.0 * std::hypot(c, s) / static_cast<double>(x.size());
}

double Rms(const std::vector<double>& x) {
  double sum = 0.0;
  for (double v : x) sum += v * v;
  return std::sqrt(sum / static_cast<double>(x.size()));
}

// The digital Butterworth passes a tone with the closed-form gain
// 1/√(1 + (tan(πf/fs)/tan(πfc/fs))^(2n)): −3 dB at the cut-off.
TEST(ButterworthLowPass, ToneGainFollowsTheClosedForm) {
  const double fs = 1000.0;
  for (int order : {1, 2, 4}) {
    for (double f : {10.0, 60.0, 100.0, 180.0, 320.0}) {
      ButterworthLowPass filter(order, 100.0, fs);
      std::vector<double> out;
      for (int k = 0; k < 3000; ++k) {
        const double y = filter.Step(Eigen::Vector3d::Constant(std::sin(2.0 * M_PI * f * k / fs)))[0];
        if (k >= 1000) out.push_back(y);  // after the transient
      }
      EXPECT_NEAR(ToneAmplitude(out, f, fs), filter.Gain(f), 2e-3) << "order " << order << ", " << f << " Hz";
    }
    EXPECT_NEAR(ButterworthLowPass(order, 100.0, fs).Gain(100.0), 1.0 / std::sqrt(2.0), 1e-12);
  }
}

// The aliasing path: vibration at the physics rate (1 kHz) through the
// anti-alias filter, kept every 5th sample (200 Hz).  A pure 180 Hz tone,
// above the 100 Hz Nyquist frequency, appears at its alias |180 − 200| =
// 20 Hz with the filter's gain at 180 Hz; with no filter, whole.
TEST(ImuModel, ToneAboveNyquistAppearsAtItsAliasAttenuatedByTheFilter) {
  for (double cutoff : {0.0, 80.0}) {
    ImuHardwareParams hw;
    hw.anti_alias_hz = cutoff;
    hw.anti_alias_order = 2;
    ImuModel imu(Noiseless(), 1, hw, 1000.0);
    std::vector<double> accel_x, gyro_z;
    for (int k = 0; k < 5000; ++k) {
      Vibration v;
      v.f_B.x() = 0.5 * std::sin(2.0 * M_PI * 180.0 * k / 1000.0);
      v.omega_B.z() = 0.01 * std::cos(2.0 * M_PI * 180.0 * k / 1000.0);
      imu.Vibrate(v);
      if (k % 5 != 0) continue;
      const ImuSample s = imu.Measure(k * 1'000'000LL, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81));
      if (k >= 1000) {
        accel_x.push_back(s.f_B.x());
        gyro_z.push_back(s.omega_B.z());
      }
    }
    const double gain = cutoff > 0 ? ButterworthLowPass(2, cutoff, 1000.0).Gain(180.0) : 1.0;
    EXPECT_NEAR(ToneAmplitude(accel_x, 20.0, 200.0), 0.5 * gain, 0.005 * gain) << cutoff;
    EXPECT_NEAR(ToneAmplitude(gyro_z, 20.0, 200.0), 0.01 * gain, 1e-4 * gain) << cutoff;
    // All of the output's energy is the alias.
    EXPECT_NEAR(Rms(accel_x), 0.5 * gain / std::sqrt(2.0), 0.01 * gain) << cutoff;
  }
}

// Vibration with every component off and no speed wander.
ImuVibrationParams Silent() {
  ImuVibrationParams p;
  p.enabled = true;
  p.speed_wander = 0.0;
  p.shaft_accel_m_s2 = p.blade_pass_accel_m_s2 = p.frame_accel_m_s2 = Eigen::Vector3d::Zero();
  p.shaft_gyro_rad_s = p.blade_pass_gyro_rad_s = p.frame_gyro_rad_s = Eigen::Vector3d::Zero();
  return p;
}

// One rotor at thrust T (the others stopped) turns at Ω_h·√(T/T_h), and its
// shaft tone of configured hover rms A reaches (T/T_h)·A/2 on that axis
// (√(2/4)·A amplitude).  Standing rotors do not vibrate.
TEST(RotorVibration, ShaftToneFollowsRotorSpeedAndThrust) {
  ImuVibrationParams p = Silent();
  p.hover_rotor_speed_hz = 70.0;
  p.shaft_accel_m_s2 = Eigen::Vector3d(0.4, 0.0, 0.0);
  p.blade_pass_gyro_rad_s = Eigen::Vector3d(0.0, 0.0, 0.02);
  const double hover_N = 8.0;
  for (double load : {0.0, 1.0, 2.25}) {
    RotorVibration vib(p, hover_N, 1e-3, 3);
    std::vector<double> ax, gz;
    for (int k = 0; k < 2000; ++k) {
      const Vibration v = vib.Step({load * hover_N, 0.0, 0.0, 0.0});
      ax.push_back(v.f_B.x());
      gz.push_back(v.omega_B.z());
      EXPECT_EQ(v.f_B.y(), 0.0);
    }
    const double f_shaft = 70.0 * std::sqrt(load);
    EXPECT_NEAR(Rms(ax), load * 0.4 / 2.0, 0.002) << load;
    EXPECT_NEAR(Rms(gz), load * 0.02 / 2.0, 1e-4) << load;
    if (load > 0) {
      EXPECT_NEAR(ToneAmplitude(ax, f_shaft, 1000.0), load * 0.4 / std::sqrt(2.0), 0.01) << load;
      EXPECT_NEAR(ToneAmplitude(gz, 2.0 * f_shaft, 1000.0), load * 0.02 / std::sqrt(2.0), 5e-4) << load;
    }
  }
}

// The frame resonance at hover has the configured rms, and its power sits
// around the resonance: more in the octave about it than in the one below.
TEST(RotorVibration, FrameResonanceHasConfiguredRms) {
  ImuVibrationParams p = Silent();
  p.frame_accel_m_s2 = Eigen::Vector3d(0.3, 0.2, 0.1);
  p.frame_resonance_hz = 90.0;
  p.frame_damping = 0.2;
  RotorVibration vib(p, 8.0, 1e-3, 5);
  std::vector<std::vector<double>> a(3);
  for (int k = 0; k < 200'000; ++k) {
    const Vibration v = vib.Step({8.0, 8.0, 8.0, 8.0});
    for (int i = 0; i < 3; ++i) a[i].push_back(v.f_B[i]);
  }
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(Rms(a[i]) / p.frame_accel_m_s2[i], 1.0, 0.03) << i;
  double near = 0.0, below = 0.0;
  for (double f = 64.0; f < 128.0; f += 2.0) near += std::pow(ToneAmplitude(a[0], f, 1000.0), 2);
  for (double f = 32.0; f < 64.0; f += 1.0) below += std::pow(ToneAmplitude(a[0], f, 1000.0), 2);
  EXPECT_GT(near, 2.0 * below);
}

// Scale-factor and misalignment errors are drawn with their configured
// spread and act on the truth; stamp jitter has its spread and keeps order.
TEST(ImuModel, ScaleMisalignmentAndJitterHaveTheirConfiguredSpread) {
  ImuHardwareParams hw;
  hw.scale_factor_sigma = 0.01;
  hw.misalignment_sigma_rad = 0.002;
  hw.stamp_jitter_s = 0.0005;
  double scale_sq = 0.0, mis_sq = 0.0;
  const int runs = 400;
  for (int seed = 0; seed < runs; ++seed) {
    const Eigen::Matrix3d e = ImuModel(Noiseless(), 1, hw, 1000.0, seed).accel_errors() - Eigen::Matrix3d::Identity();
    scale_sq += e.diagonal().squaredNorm();
    mis_sq += e.squaredNorm() - e.diagonal().squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(scale_sq / (3.0 * runs)), 0.01, 0.001);
  EXPECT_NEAR(std::sqrt(mis_sq / (6.0 * runs)), 0.002, 0.0002);

  ImuModel imu(Noiseless(), 1, hw, 1000.0, 9);
  const Eigen::Vector3d f(0.5, -0.3, 9.81), w(0.1, 0.2, -0.3);
  double jitter_sq = 0.0;
  std::int64_t last = -1;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const std::int64_t t = k * 5'000'000LL;
    const ImuSample s = imu.Measure(t, w, f);
    EXPECT_TRUE(s.f_B.isApprox(imu.accel_errors() * f, 1e-12));
    EXPECT_TRUE(s.omega_B.isApprox(imu.gyro_errors() * w, 1e-12));
    EXPECT_GT(s.t_ns, last);
    last = s.t_ns;
    jitter_sq += std::pow((s.t_ns - t) * 1e-9, 2);
  }
  EXPECT_NEAR(std::sqrt(jitter_sq / n), 0.0005, 0.00003);
}

}  // namespace
}  // namespace murk::sim
