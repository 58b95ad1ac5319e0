// An EuRoC ASL dataset on disk as a SensorSource (Burri et al. 2016):
//   <path>/mav0/ (or <path> itself being mav0/ or holding cam*/ and imu0/):
//     camN/sensor.yaml, camN/data.csv ("#timestamp [ns],filename"), camN/data/*.png|jpg
//     imu0/sensor.yaml, imu0/data.csv (t [ns], ω_x, ω_y, ω_z [rad/s], a_x, a_y, a_z [m/s²])
//     state_groundtruth_estimate0/data.csv (optional: t [ns], p, q w x y z, v, b_g, b_a)
// Cameras: the first camN (in name order) with 8-bit images is the visible
// camera, the first with 16-bit images (raw counts, murk's thermal camera)
// the thermal one; further cameras are not used (`unused_cameras`).  With
// cameras, the stream ends at the last image: IMU samples after it are not
// replayed.  Everything is checked when the dataset is opened (folders,
// sensor.yaml, time order, image files, each camera's first image's size
// and depth); each later image is checked as it is read.  Errors:
// ConfigError naming the file and line or key.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/sensor_source.h"

namespace murk::drivers {

/// The IMU samples of an EuRoC dataset (imu0/data.csv, checked as the
/// dataset's constructor checks it), for tools that need the IMU alone.
std::vector<ImuSample> ReadEurocImu(const std::string& path);

class EurocDataset : public SensorSource {
 public:
  explicit EurocDataset(const std::string& path);

  const SensorCalibration& calibration() const override { return calibration_; }
  std::optional<SensorMessage> Next() override;

  /// state_groundtruth_estimate0/data.csv (no body rate: the file has none).
  const std::vector<GroundTruthSample>& ground_truth() const override { return ground_truth_; }
  /// The folder feeding each camera ("" when it has none), e.g. "cam0".
  std::string camera_origin(CameraId c) const override { return cameras_[static_cast<std::size_t>(IndexOf(c))].name; }
  std::vector<std::string> unused_cameras() const override { return unused_cameras_; }

 private:
  struct Frame {
    std::int64_t t_ns;
    std::string file;
  };
  struct Camera {
    std::string name;  // "" when absent
    std::vector<Frame> frames;
    std::size_t next{0};
    Image::Format format{Image::Format::kMono8};
  };
  Image ReadImage(CameraId id, const Frame& frame) const;

  SensorCalibration calibration_;
  std::vector<ImuSample> imu_;
  std::size_t next_imu_{0};
  std::array<Camera, kCameraCount> cameras_;
  std::vector<std::string> unused_cameras_;
  std::vector<GroundTruthSample> ground_truth_;
};

}  // namespace murk::drivers
