// Sensor data written as an EuRoC ASL dataset (the layout
// drivers/euroc_dataset.h reads, and ROVIO's, OpenVINS's and Basalt's
// EuRoC readers take):
//   DIR/mav0/imu0/{sensor.yaml, data.csv}
//   DIR/mav0/cam0/{sensor.yaml, data.csv, data/<t_ns>.png}   visible, 8-bit
//   DIR/mav0/cam1/{sensor.yaml, data.csv, data/<t_ns>.png}   thermal, 16-bit raw counts
//   DIR/mav0/state_groundtruth_estimate0/data.csv            when truth is added
// A camera the calibration disables gets no folder.  Numbers are written
// to 17 significant digits, so EurocDataset reads back exactly what was
// added (images bit for bit; kalibr_yaml.h).
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "drivers/sensor_source.h"
#include "models/output_folder.h"

namespace murk::drivers {

class EurocRecorder : public SensorRecorder {
 public:
  /// Creates DIR/mav0 and its folders; DIR must not exist.
  EurocRecorder(const std::filesystem::path& dir, const SensorCalibration& calibration);

  void Add(const SensorMessage& message) override;
  void AddGroundTruth(const GroundTruthSample& sample) override;
  void Finish() override;

 private:
  std::filesystem::path root_;  // DIR/mav0
  SensorCalibration calibration_;
  File imu_;
  std::array<File, kCameraCount> cameras_;
  File truth_;
};

/// Significant digits of the rows below: a recording's, which a replay
/// reads back bit for bit, and a run folder's, to be read by eye and by
/// evaluation (0.1 µm at 100 m; 1e-9 of a reading).
constexpr int kExactDigits = 17;
constexpr int kRunFolderDigits = 9;

/// EuRoC's ground-truth rows (state_groundtruth_estimate0/data.csv and a
/// simulated run's groundtruth.csv): t [ns], p (m), q (w x y z), v (m/s),
/// b_g (rad/s), b_a (m/s²), numbers to `digits` significant digits.
void WriteEurocGroundTruthHeader(std::FILE* f);
void WriteEurocGroundTruthRow(std::FILE* f, const GroundTruthSample& s, int digits = kExactDigits);
/// EuRoC's IMU rows (imu0/data.csv and a run's imu.csv): t [ns], ω (rad/s), f (m/s²).
void WriteEurocImuHeader(std::FILE* f);
void WriteEurocImuRow(std::FILE* f, const ImuSample& s, int digits = kExactDigits);

}  // namespace murk::drivers
