#include "drivers/euroc_recorder.h"

#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "drivers/kalibr_yaml.h"
#include "models/params.h"

namespace murk::drivers {
namespace fs = std::filesystem;
namespace {

// cam0 the visible camera, cam1 the thermal one.
std::string FolderOf(CameraId c) { return "cam" + std::to_string(IndexOf(c)); }

void Check(std::FILE* f, const fs::path& path) {
  if (std::ferror(f)) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace

void WriteEurocGroundTruthHeader(std::FILE* f) {
  std::fputs(
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
      "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
      "b_a_RS_S_z [m s^-2]\n",
      f);
}

void WriteEurocGroundTruthRow(std::FILE* f, const GroundTruthSample& g, int digits) {
  const VehicleState& s = g.state;
  std::fprintf(f,
               "%lld,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g\n",
               static_cast<long long>(s.t_ns), digits, s.p_W_B.x(), digits, s.p_W_B.y(), digits, s.p_W_B.z(), digits,
               s.q_W_B.w(), digits, s.q_W_B.x(), digits, s.q_W_B.y(), digits, s.q_W_B.z(), digits, s.v_W.x(), digits,
               s.v_W.y(), digits, s.v_W.z(), digits, g.gyro_bias.x(), digits, g.gyro_bias.y(), digits,
               g.gyro_bias.z(), digits, g.accel_bias.x(), digits, g.accel_bias.y(), digits, g.accel_bias.z());
}

void WriteEurocImuHeader(std::FILE* f) {
  std::fputs(
      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
      "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n",
      f);
}

void WriteEurocImuRow(std::FILE* f, const ImuSample& m, int digits) {
  std::fprintf(f, "%lld,%.*g,%.*g,%.*g,%.*g,%.*g,%.*g\n", static_cast<long long>(m.t_ns), digits, m.omega_B.x(), digits,
               m.omega_B.y(), digits, m.omega_B.z(), digits, m.f_B.x(), digits, m.f_B.y(), digits, m.f_B.z());
}

EurocRecorder::EurocRecorder(const fs::path& dir, const SensorCalibration& calibration)
    : root_(dir / "mav0"), calibration_(calibration) {
  StagedFolder::RefuseExisting(dir, "recording");
  fs::create_directories(root_ / "imu0");
  imu_ = OpenForWriting(root_ / "imu0" / "data.csv");
  WriteEurocImuHeader(imu_.get());
  for (const CameraId c : kCameraIds) {
    if (!calibration_.rig[c].enabled) continue;
    fs::create_directories(root_ / FolderOf(c) / "data");
    File& f = cameras_[static_cast<std::size_t>(IndexOf(c))];
    f = OpenForWriting(root_ / FolderOf(c) / "data.csv");
    std::fputs("#timestamp [ns],filename\n", f.get());
  }
}

void EurocRecorder::Add(const SensorMessage& message) {
  if (const ImuSample* s = std::get_if<ImuSample>(&message)) {
    WriteEurocImuRow(imu_.get(), *s);
    return;
  }
  const Image& im = std::get<Image>(message);
  File& csv = cameras_[static_cast<std::size_t>(IndexOf(im.camera))];
  if (!csv) throw std::logic_error(std::string("EurocRecorder: an image of the disabled ") + NameOf(im.camera) + " camera");
  const bool wide = im.format == Image::Format::kMono16;
  // cv::Mat over the message's bytes, not copied; imwrite only reads it.
  const cv::Mat m(im.height, im.width, wide ? CV_16UC1 : CV_8UC1, const_cast<std::uint8_t*>(im.data.data()));
  const std::string name = std::to_string(im.t_ns) + ".png";
  const fs::path file = root_ / FolderOf(im.camera) / "data" / name;
  // Compression level 1: a fifth of the default's time for 10–20 % more bytes.
  if (!cv::imwrite(file.string(), m, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw std::runtime_error(file.string() + ": cannot write");
  std::fprintf(csv.get(), "%lld,%s\n", static_cast<long long>(im.t_ns), name.c_str());
}

void EurocRecorder::AddGroundTruth(const GroundTruthSample& sample) {
  if (!truth_) {
    fs::create_directories(root_ / "state_groundtruth_estimate0");
    truth_ = OpenForWriting(root_ / "state_groundtruth_estimate0" / "data.csv");
    WriteEurocGroundTruthHeader(truth_.get());
  }
  WriteEurocGroundTruthRow(truth_.get(), sample);
}

void EurocRecorder::Finish() {
  auto close = [](File& f, const fs::path& path) {
    if (!f) return;
    Check(f.get(), path);
    if (std::fclose(f.release()) != 0) throw std::runtime_error(path.string() + ": cannot write");
  };
  close(imu_, root_ / "imu0" / "data.csv");
  close(truth_, root_ / "state_groundtruth_estimate0" / "data.csv");
  WriteImuSensorYaml((root_ / "imu0" / "sensor.yaml").string(), calibration_.imu, "murk IMU (the believed noise)");
  for (const CameraId c : kCameraIds) {
    File& f = cameras_[static_cast<std::size_t>(IndexOf(c))];
    if (!f) continue;
    close(f, root_ / FolderOf(c) / "data.csv");
    WriteCameraSensorYaml((root_ / FolderOf(c) / "sensor.yaml").string(), calibration_.rig[c],
                          std::string("murk ") + NameOf(c) + " camera (the believed calibration)");
  }
}

}  // namespace murk::drivers
