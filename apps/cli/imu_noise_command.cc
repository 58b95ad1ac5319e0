#include "apps/cli/imu_noise_command.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "drivers/recording.h"
#include "models/output_folder.h"
#include "models/params.h"
#include "calibration/sensor_statistics.h"

namespace murk::calibration {
namespace {

// Each axis's Allan deviation and its Kalibr-style fit.
struct AxisFits {
  double tau0_s{0.0};  // the median sample interval
  std::vector<double> tau_s;
  std::array<std::vector<double>, 6> adev;  // gyro x y z, accel x y z
  std::array<AllanNoise, 6> fit;
};

AxisFits Fit(const std::vector<ImuSample>& s) {
  std::vector<std::int64_t> t;
  for (const ImuSample& x : s) t.push_back(x.t_ns);
  const double tau0 = SampleIntervals(t).median_s;
  const std::vector<int> m = AllanClusterSizes(s.size());
  AxisFits f;
  f.tau0_s = tau0;
  for (int k : m) f.tau_s.push_back(k * tau0);
  for (int c = 0; c < 6; ++c) {
    std::vector<double> x;
    x.reserve(s.size());
    for (const ImuSample& v : s) x.push_back(c < 3 ? v.omega_B[c] : v.f_B[c - 3]);
    f.adev[c] = AllanDeviation(x, tau0, m);
    f.fit[c] = FitAllanNoise(f.tau_s, f.adev[c]);
  }
  return f;
}

// The noise of the samples: the mean over the three axes of each sensor's
// fit.  A random walk that is only an upper bound (the curve never rose:
// too short a recording) clears its `bounded`.
struct ImuNoiseEstimate {
  ImuNoiseParams noise;
  bool gyro_walk_bounded{true}, accel_walk_bounded{true};
};

ImuNoiseEstimate Combine(const AxisFits& f) {
  ImuNoiseEstimate e;
  e.noise.rate_hz = 1.0 / f.tau0_s;
  auto mean = [&](int first, auto member) {
    double sum = 0.0;
    for (int c = first; c < first + 3; ++c) sum += f.fit[c].*member;
    return sum / 3.0;
  };
  e.noise.gyro_noise_density_rad_s_rthz = mean(0, &AllanNoise::white_density);
  e.noise.gyro_random_walk_rad_s2_rthz = mean(0, &AllanNoise::random_walk);
  e.noise.accel_noise_density_m_s2_rthz = mean(3, &AllanNoise::white_density);
  e.noise.accel_random_walk_m_s3_rthz = mean(3, &AllanNoise::random_walk);
  for (int c = 0; c < 6; ++c)
    (c < 3 ? e.gyro_walk_bounded : e.accel_walk_bounded) &= f.fit[c].random_walk_bounded;
  return e;
}

}  // namespace

int CalibrateImuNoise(const ImuNoiseOptions& o) {
  StagedFolder::RefuseExisting(o.out_dir, "--out");
  std::vector<ImuSample> all = drivers::ReadRecordingImu(o.dataset);
  if (all.empty()) throw ConfigError(o.dataset + ": no IMU samples");
  std::vector<ImuSample> s;
  for (const ImuSample& x : all) {
    const double since = ToSeconds(x.t_ns - all.front().t_ns);
    if (!o.span || (since >= o.span->first && since < o.span->second)) s.push_back(x);
  }
  if (s.size() < 1000)
    throw ConfigError(o.dataset + (o.span ? ": --span " + FormatDouble(o.span->first) + ":" + FormatDouble(o.span->second) : std::string()) +
                      ": " + std::to_string(s.size()) + " IMU samples; the Allan deviation needs a static recording of minutes (at least 1000 samples)");
  const AxisFits f = Fit(s);
  const ImuNoiseEstimate e = Combine(f);
  const double minutes = ToSeconds(s.back().t_ns - s.front().t_ns) / 60.0;

  StagedFolder folder(o.out_dir, "--out");
  char yaml[1024];
  std::snprintf(yaml, sizeof yaml,
                "# murk calibrate imu-noise %s: Allan deviation of %.1f min of samples\n"
                "# (noise densities read at tau = 1 s on the -1/2 slope line, random walks at\n"
                "# tau = 3 s on the +1/2 slope line; the mean over the three axes)%s\n"
                "accelerometer_noise_density: %.6g  # m/s^2/sqrt(Hz)\n"
                "accelerometer_random_walk: %.6g    # m/s^3/sqrt(Hz)\n"
                "gyroscope_noise_density: %.6g      # rad/s/sqrt(Hz)\n"
                "gyroscope_random_walk: %.6g        # rad/s^2/sqrt(Hz)\n"
                "rostopic: /imu0\n"
                "update_rate: %.6g\n",
                o.dataset.c_str(), minutes,
                e.gyro_walk_bounded && e.accel_walk_bounded
                    ? ""
                    : "\n# The Allan deviation never rose: the random walks are upper bounds (record longer)",
                e.noise.accel_noise_density_m_s2_rthz, e.noise.accel_random_walk_m_s3_rthz,
                e.noise.gyro_noise_density_rad_s_rthz, e.noise.gyro_random_walk_rad_s2_rthz, e.noise.rate_hz);
  WriteText(folder.dir() / "imu.yaml", yaml);
  nlohmann::ordered_json j;
  j["dataset"] = o.dataset;
  j["minutes"] = minutes;
  j["tau_s"] = f.tau_s;
  const char* names[] = {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"};
  for (int c = 0; c < 6; ++c)
    j["axes"][names[c]] = {{"adev", f.adev[c]},
                           {"white_density", f.fit[c].white_density},
                           {"random_walk", f.fit[c].random_walk},
                           {"random_walk_bounded", f.fit[c].random_walk_bounded}};
  j["imu"] = {{"gyroscope_noise_density", e.noise.gyro_noise_density_rad_s_rthz},
              {"gyroscope_random_walk", e.noise.gyro_random_walk_rad_s2_rthz},
              {"accelerometer_noise_density", e.noise.accel_noise_density_m_s2_rthz},
              {"accelerometer_random_walk", e.noise.accel_random_walk_m_s3_rthz},
              {"update_rate", e.noise.rate_hz}};
  WriteText(folder.dir() / "allan.json", j.dump(1) + "\n");
  folder.Commit();
  std::printf("%s: %.1f min at %.1f Hz\n  gyroscope_noise_density      %.4g rad/s/sqrt(Hz)\n"
              "  gyroscope_random_walk        %.4g rad/s^2/sqrt(Hz)%s\n"
              "  accelerometer_noise_density  %.4g m/s^2/sqrt(Hz)\n"
              "  accelerometer_random_walk    %.4g m/s^3/sqrt(Hz)%s\n%s/imu.yaml\n",
              o.dataset.c_str(), minutes, e.noise.rate_hz, e.noise.gyro_noise_density_rad_s_rthz,
              e.noise.gyro_random_walk_rad_s2_rthz, e.gyro_walk_bounded ? "" : " (upper bound)",
              e.noise.accel_noise_density_m_s2_rthz, e.noise.accel_random_walk_m_s3_rthz,
              e.accel_walk_bounded ? "" : " (upper bound)", o.out_dir.c_str());
  return 0;
}

}  // namespace murk::calibration
