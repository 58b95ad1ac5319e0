// `murk calibrate imu-noise DATASET`: the IMU's white-noise densities and
// random walks from the Allan deviation of a static recording (the method
// of Kalibr and allan_variance_ros: calibration/sensor_statistics.h,
// FitAllanNoise), written as a Kalibr imu.yaml.  This is how a user sets
// the filter's IMU noise for a real vehicle, and how murk's own scenarios
// set theirs from a simulated hover.
//
// Output folder: imu.yaml (Kalibr: accelerometer_noise_density, …,
// update_rate), allan.json (τ and σ per axis, the fit per axis and the mean
// over axes that imu.yaml holds).
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace murk::calibration {

struct ImuNoiseOptions {
  std::string dataset;
  std::optional<std::pair<double, double>> span;  // seconds from the first sample
  std::string out_dir;
};

/// The command; returns the exit code.
int CalibrateImuNoise(const ImuNoiseOptions& options);

}  // namespace murk::calibration
