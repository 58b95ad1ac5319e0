#include "drivers/euroc_dataset.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "drivers/kalibr_yaml.h"
#include "models/params.h"

namespace murk::drivers {
namespace fs = std::filesystem;
namespace {

// The rows of an ASL data.csv: '#' lines skipped, the first field an
// integer stamp in ns (strictly increasing), then `numbers` numbers, or
// one file name when `numbers` is 0.
struct CsvRow {
  int line;
  std::int64_t t_ns;
  std::vector<double> values;
  std::string name;
};

std::vector<CsvRow> ReadCsv(const fs::path& path, int numbers) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot read");
  std::vector<CsvRow> rows;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path.string() + ":" + std::to_string(n) + ": ";
    CsvRow row{n, 0, {}, {}};
    const char* c = line.c_str();
    char* end = nullptr;
    const long long t = std::strtoll(c, &end, 10);
    if (end == c || t < 0) throw ConfigError(where + "expected a time stamp in ns first");
    row.t_ns = t;
    c = end;
    if (numbers == 0) {
      if (*c != ',') throw ConfigError(where + "expected 'timestamp,filename'");
      row.name = std::string(c + 1);
      row.name.erase(0, row.name.find_first_not_of(' '));
      if (row.name.empty()) throw ConfigError(where + "expected 'timestamp,filename'");
    } else {
      for (int k = 0; k < numbers; ++k) {
        while (*c == ' ') ++c;
        if (*c != ',') throw ConfigError(where + "expected " + std::to_string(numbers + 1) + " comma-separated fields");
        ++c;
        const double v = std::strtod(c, &end);
        if (end == c) throw ConfigError(where + "field " + std::to_string(k + 2) + " is not a number");
        row.values.push_back(v);
        c = end;
      }
    }
    if (!rows.empty() && row.t_ns <= rows.back().t_ns)
      throw ConfigError(where + "time stamps must increase (" + std::to_string(row.t_ns) + " after " +
                        std::to_string(rows.back().t_ns) + ")");
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw ConfigError(path.string() + ": no data rows");
  return rows;
}

fs::path DatasetRoot(const fs::path& path) {
  if (!fs::is_directory(path)) throw ConfigError(path.string() + ": not a dataset folder");
  const fs::path root = fs::is_directory(path / "mav0") ? path / "mav0" : path;
  if (!fs::is_directory(root / "imu0"))
    throw ConfigError(root.string() + ": not an EuRoC ASL dataset (no imu0/ folder)");
  return root;
}

}  // namespace

std::vector<ImuSample> ReadEurocImu(const std::string& path) {
  std::vector<ImuSample> imu;
  for (const CsvRow& r : ReadCsv(DatasetRoot(path) / "imu0" / "data.csv", 6))
    imu.push_back({r.t_ns, Eigen::Vector3d(r.values[0], r.values[1], r.values[2]),
                   Eigen::Vector3d(r.values[3], r.values[4], r.values[5])});
  return imu;
}

EurocDataset::EurocDataset(const std::string& path) {
  const fs::path root = DatasetRoot(path);
  calibration_.imu = ReadImuSensorYaml((root / "imu0" / "sensor.yaml").string());
  imu_ = ReadEurocImu(path);

  calibration_.rig.visible.enabled = false;
  calibration_.rig.thermal.enabled = false;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory() && e.path().filename().string().rfind("cam", 0) == 0) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  for (const std::string& name : names) {
    const fs::path dir = root / name;
    const std::vector<CsvRow> rows = ReadCsv(dir / "data.csv", 0);
    auto file_of = [&](const CsvRow& r) { return (dir / "data" / r.name).string(); };
    if (!fs::is_directory(dir / "data"))
      throw ConfigError((dir / "data").string() + "/: missing (" + name + "/data.csv lists its images)");
    if (!fs::is_regular_file(file_of(rows.front())))
      throw ConfigError((dir / "data.csv").string() + ":" + std::to_string(rows.front().line) + ": " +
                        file_of(rows.front()) + ": no such image");
    const cv::Mat first = cv::imread(file_of(rows.front()), cv::IMREAD_UNCHANGED);
    if (first.empty())
      throw ConfigError((dir / "data.csv").string() + ":" + std::to_string(rows.front().line) + ": " +
                        file_of(rows.front()) + ": no such image, or not one OpenCV can read");
    if (first.channels() != 1 || (first.depth() != CV_8U && first.depth() != CV_16U))
      throw ConfigError(file_of(rows.front()) + ": expected a single-channel 8-bit or 16-bit image");
    const CameraId id = first.depth() == CV_16U ? CameraId::kThermal : CameraId::kVisible;
    Camera& cam = cameras_[static_cast<std::size_t>(IndexOf(id))];
    if (!cam.name.empty()) {  // a second camera of the same kind: not read
      unused_cameras_.push_back(name);
      continue;
    }
    std::vector<Frame> frames;
    for (const CsvRow& r : rows) {
      if (!fs::is_regular_file(file_of(r)))
        throw ConfigError((dir / "data.csv").string() + ":" + std::to_string(r.line) + ": " + file_of(r) +
                          ": no such image");
      frames.push_back({r.t_ns, file_of(r)});
    }
    CameraCalibration calib = ReadCameraSensorYaml((dir / "sensor.yaml").string());
    if (first.cols != calib.intrinsics.width || first.rows != calib.intrinsics.height)
      throw ConfigError(frames.front().file + ": " + std::to_string(first.cols) + "×" + std::to_string(first.rows) +
                        " pixels, but " + (dir / "sensor.yaml").string() + " says resolution " +
                        std::to_string(calib.intrinsics.width) + "×" + std::to_string(calib.intrinsics.height));
    (id == CameraId::kThermal ? calibration_.rig.thermal : calibration_.rig.visible) = calib;
    cam.name = name;
    cam.frames = std::move(frames);
    cam.format = id == CameraId::kThermal ? Image::Format::kMono16 : Image::Format::kMono8;
  }
  std::int64_t last_frame = -1;
  for (const Camera& c : cameras_)
    if (!c.frames.empty()) last_frame = std::max(last_frame, c.frames.back().t_ns);
  if (last_frame >= 0)
    imu_.erase(std::upper_bound(imu_.begin(), imu_.end(), last_frame,
                                [](std::int64_t t, const ImuSample& s) { return t < s.t_ns; }),
               imu_.end());

  const fs::path gt = root / "state_groundtruth_estimate0" / "data.csv";
  if (fs::exists(gt)) {
    for (const CsvRow& r : ReadCsv(gt, 16)) {
      const auto& v = r.values;
      GroundTruthSample s;
      s.state.t_ns = r.t_ns;
      s.state.p_W_B = Eigen::Vector3d(v[0], v[1], v[2]);
      s.state.q_W_B = Eigen::Quaterniond(v[3], v[4], v[5], v[6]);
      if (!(s.state.q_W_B.norm() > 0.5))
        throw ConfigError(gt.string() + ":" + std::to_string(r.line) + ": not a unit quaternion");
      s.state.q_W_B.normalize();
      s.state.v_W = Eigen::Vector3d(v[7], v[8], v[9]);
      s.gyro_bias = Eigen::Vector3d(v[10], v[11], v[12]);
      s.accel_bias = Eigen::Vector3d(v[13], v[14], v[15]);
      ground_truth_.push_back(s);
    }
  }
}

Image EurocDataset::ReadImage(CameraId id, const Frame& frame) const {
  const cv::Mat m = cv::imread(frame.file, cv::IMREAD_UNCHANGED);
  const CameraCalibration& calib = calibration_.rig[id];
  const bool wide = id == CameraId::kThermal;
  if (m.empty()) throw ConfigError(frame.file + ": not an image OpenCV can read");
  if (m.channels() != 1 || m.depth() != (wide ? CV_16U : CV_8U))
    throw ConfigError(frame.file + ": expected a single-channel " + (wide ? "16" : "8") + "-bit image like the camera's first");
  if (m.cols != calib.intrinsics.width || m.rows != calib.intrinsics.height)
    throw ConfigError(frame.file + ": not the camera's resolution");
  Image im;
  im.t_ns = frame.t_ns;
  im.camera = id;
  im.format = wide ? Image::Format::kMono16 : Image::Format::kMono8;
  im.width = m.cols;
  im.height = m.rows;
  im.bit_depth = wide ? 16 : 8;
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  im.data.assign(c.data, c.data + c.total() * c.elemSize());
  return im;
}

std::optional<SensorMessage> EurocDataset::Next() {
  // The earliest of the next IMU sample and each camera's next frame; the
  // IMU first on equal stamps.
  std::int64_t best = INT64_MAX;
  int which = -1;  // -1: IMU
  if (next_imu_ < imu_.size()) best = imu_[next_imu_].t_ns;
  for (int c = 0; c < kCameraCount; ++c) {
    const Camera& cam = cameras_[static_cast<std::size_t>(c)];
    if (cam.next < cam.frames.size() && cam.frames[cam.next].t_ns < best) {
      best = cam.frames[cam.next].t_ns;
      which = c;
    }
  }
  if (best == INT64_MAX) return std::nullopt;
  if (which < 0) return SensorMessage(imu_[next_imu_++]);
  Camera& cam = cameras_[static_cast<std::size_t>(which)];
  return SensorMessage(ReadImage(kCameraIds[static_cast<std::size_t>(which)], cam.frames[cam.next++]));
}

}  // namespace murk::drivers
