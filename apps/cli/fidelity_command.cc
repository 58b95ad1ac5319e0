#include "apps/cli/fidelity_command.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <vector>

#include "drivers/recording.h"
#include "models/output_folder.h"
#include "models/params.h"
#include "models/quantile.h"
#include "models/thermal_agc.h"
#include "calibration/sensor_statistics.h"
#include "apps/cli/python_script.h"

namespace murk::cli {
namespace {

using calibration::AllanClusterSizes;
using calibration::AllanDeviation;
using calibration::BandRms;
using calibration::ImageSharpness;
using calibration::IntervalStats;
using calibration::SampleIntervals;
using calibration::Sharpness;
using calibration::Spectrum;
using calibration::WelchPsd;

constexpr std::array<std::pair<double, double>, 4> kBands{{{1, 5}, {5, 20}, {20, 50}, {50, 100}}};
constexpr int kSegment = 256;
// KLT: corners kept per frame, the forward–backward error that ends a track.
constexpr int kMaxTracks = 150;
constexpr double kMaxForwardBackwardPx = 1.0;

// What one dataset's frames say: sharpness per frame, KLT track lengths.
class CameraStats {
 public:
  void Add(const Image& image) {
    cv::Mat mat(image.height, image.width, image.format == Image::Format::kMono16 ? CV_16UC1 : CV_8UC1,
                const_cast<std::uint8_t*>(image.data.data()));
    cv::Mat f;
    const double full = std::pow(2.0, image.bit_depth) - 1.0;
    mat.convertTo(f, CV_32F, 1.0 / full);
    const Sharpness s = ImageSharpness(f.ptr<float>(), image.width, image.height);  // convertTo: continuous
    gradient_energy_.push_back(s.gradient_energy);
    laplacian_variance_.push_back(s.laplacian_variance);
    stamps_.push_back(image.t_ns);
    cv::Mat gray;
    if (image.format == Image::Format::kMono16) {
      // Raw counts as the filter's corner detector sees them: the plateau AGC.
      gray.create(image.height, image.width, CV_8UC1);
      PlateauEqualise(reinterpret_cast<const std::uint16_t*>(image.data.data()), image.data.size() / 2, gray.data);
    } else {
      gray = mat;
    }
    Track(gray);
  }

  nlohmann::ordered_json Json() {
    nlohmann::ordered_json j;
    for (std::size_t i = 0; i < ages_.size(); ++i) lengths_.push_back(ages_[i]);  // alive at the end
    ages_.clear();
    j["frames"] = stamps_.size();
    j["gradient_energy_median"] = Quantile(gradient_energy_, 0.5);
    j["laplacian_variance_median"] = Quantile(laplacian_variance_, 0.5);
    const IntervalStats t = SampleIntervals(stamps_);
    j["track_length_frames"] = {{"tracks", lengths_.size()},
                                {"median", Quantile(lengths_, 0.5)},
                                {"mean", lengths_.empty() ? 0.0 : std::accumulate(lengths_.begin(), lengths_.end(), 0.0) / lengths_.size()},
                                {"p90", Quantile(lengths_, 0.9)}};
    j["track_length_s_median"] = Quantile(lengths_, 0.5) * t.median_s;
    j["track_lengths"] = lengths_;
    return j;
  }

  const std::vector<std::int64_t>& stamps() const { return stamps_; }

 private:
  void Track(const cv::Mat& gray) {
    if (!last_.empty() && !points_.empty()) {
      std::vector<cv::Point2f> next, back;
      std::vector<unsigned char> ok, ok_back;
      std::vector<float> err;
      cv::calcOpticalFlowPyrLK(last_, gray, points_, next, ok, err, cv::Size(21, 21), 3);
      cv::calcOpticalFlowPyrLK(gray, last_, next, back, ok_back, err, cv::Size(21, 21), 3);
      std::vector<cv::Point2f> kept;
      std::vector<double> kept_ages;
      for (std::size_t i = 0; i < points_.size(); ++i) {
        const bool alive = ok[i] && ok_back[i] && cv::norm(back[i] - points_[i]) < kMaxForwardBackwardPx &&
                           next[i].x >= 0 && next[i].y >= 0 && next[i].x < gray.cols && next[i].y < gray.rows;
        if (alive) {
          kept.push_back(next[i]);
          kept_ages.push_back(ages_[i] + 1);
        } else {
          lengths_.push_back(ages_[i]);
        }
      }
      points_ = std::move(kept);
      ages_ = std::move(kept_ages);
    }
    if (static_cast<int>(points_.size()) < kMaxTracks / 2) {
      cv::Mat mask(gray.size(), CV_8U, cv::Scalar(255));
      for (const cv::Point2f& p : points_) cv::circle(mask, p, 10, cv::Scalar(0), -1);
      std::vector<cv::Point2f> fresh;
      cv::goodFeaturesToTrack(gray, fresh, kMaxTracks - static_cast<int>(points_.size()), 0.01, 10, mask);
      for (const cv::Point2f& p : fresh) {
        points_.push_back(p);
        ages_.push_back(1);
      }
    }
    last_ = gray.clone();
  }

  std::vector<double> gradient_energy_, laplacian_variance_;
  std::vector<std::int64_t> stamps_;
  cv::Mat last_;
  std::vector<cv::Point2f> points_;
  std::vector<double> ages_;     // frames each live track has been seen in
  std::vector<double> lengths_;  // of the tracks that ended
};

struct DatasetStats {
  std::string path;
  double span_from_s{0.0}, span_to_s{0.0};
  double imu_rate_hz{0.0};  // 1 / the span's median sample interval
  std::vector<std::int64_t> imu_t_ns;
  std::array<std::vector<double>, 6> imu;  // gyro x y z, accel x y z
  std::map<CameraId, CameraStats> cameras;
  // The whole recording's IMU, for its static segment (the spans are for
  // the in-flight statistics).
  std::vector<std::int64_t> all_t_ns;
  std::int64_t first_ns{0};
  std::array<std::vector<double>, 6> all_imu;
};

DatasetStats Read(const std::string& path, const std::optional<std::pair<double, double>>& span, const char* option) {
  DatasetStats d;
  d.path = path;
  const std::vector<ImuSample> imu = drivers::ReadRecordingImu(path);
  if (imu.empty()) throw ConfigError(path + ": no IMU samples");
  const double from = span ? span->first : 0.0, to = span ? span->second : 1e300;
  // Seconds from the dataset's first sample (the IMU's or, earlier, an image).
  std::int64_t first = imu.front().t_ns;
  auto inside = [&](std::int64_t t) {
    const double since = ToSeconds(t - first);
    return since >= from && since < to;
  };
  // The images as they stream (the IMU is read whole above).
  std::unique_ptr<drivers::SensorSource> source = drivers::OpenRecording(path, "");
  bool first_image = true;
  while (std::optional<SensorMessage> m = source->Next()) {
    const Image* image = std::get_if<Image>(&*m);
    if (!image) continue;
    if (first_image) first = std::min(first, image->t_ns);
    first_image = false;
    if (inside(image->t_ns)) d.cameras[image->camera].Add(*image);
  }
  for (const ImuSample& s : imu) {
    d.all_t_ns.push_back(s.t_ns);
    for (int k = 0; k < 3; ++k) {
      d.all_imu[k].push_back(s.omega_B[k]);
      d.all_imu[3 + k].push_back(s.f_B[k]);
    }
    if (!inside(s.t_ns)) continue;
    d.imu_t_ns.push_back(s.t_ns);
    for (int k = 0; k < 3; ++k) {
      d.imu[k].push_back(s.omega_B[k]);
      d.imu[3 + k].push_back(s.f_B[k]);
    }
  }
  if (d.imu_t_ns.size() < 2 * kSegment)
    throw ConfigError(path + (span ? std::string(": ") + option + " " + FormatDouble(from) + ":" + FormatDouble(to) : std::string()) +
                      ": " + std::to_string(d.imu_t_ns.size()) + " IMU samples, need at least " +
                      std::to_string(2 * kSegment) + " for the spectra");
  d.first_ns = first;
  d.span_from_s = std::max(from, ToSeconds(d.imu_t_ns.front() - first));
  d.span_to_s = ToSeconds(d.imu_t_ns.back() - first);
  d.imu_rate_hz = 1.0 / SampleIntervals(d.imu_t_ns).median_s;
  return d;
}

// The longest run of 1 s windows of the whole recording whose gyro norm
// varies less than twice the quietest window's (the vehicle standing
// still); [begin, end) samples.
std::pair<std::size_t, std::size_t> StaticSegment(const DatasetStats& d) {
  const std::size_t w = static_cast<std::size_t>(std::lround(d.imu_rate_hz));
  const std::size_t windows = d.all_t_ns.size() / w;
  std::vector<double> spread(windows);
  for (std::size_t i = 0; i < windows; ++i) {
    double s = 0.0, s2 = 0.0;
    for (std::size_t k = i * w; k < (i + 1) * w; ++k) {
      const double g = std::sqrt(d.all_imu[0][k] * d.all_imu[0][k] + d.all_imu[1][k] * d.all_imu[1][k] + d.all_imu[2][k] * d.all_imu[2][k]);
      s += g;
      s2 += g * g;
    }
    spread[i] = std::sqrt(std::max(0.0, s2 / w - (s / w) * (s / w)));
  }
  if (windows == 0) return {0, 0};
  const double limit = 2.0 * *std::min_element(spread.begin(), spread.end());
  std::size_t best_begin = 0, best_len = 0;
  for (std::size_t i = 0; i < windows;) {
    std::size_t j = i;
    while (j < windows && spread[j] <= limit) ++j;
    if (j - i > best_len) {
      best_begin = i;
      best_len = j - i;
    }
    i = j + 1;
  }
  return {best_begin * w, (best_begin + best_len) * w};
}

nlohmann::ordered_json AllanJson(const DatasetStats& d) {
  const auto [begin, end] = StaticSegment(d);
  nlohmann::ordered_json j;
  const double rate = d.imu_rate_hz;
  j["static_from_s"] = end > begin ? ToSeconds(d.all_t_ns[begin] - d.first_ns) : 0.0;
  j["static_to_s"] = end > begin ? ToSeconds(d.all_t_ns[end - 1] - d.first_ns) : 0.0;
  const std::vector<int> m = AllanClusterSizes(end - begin);
  std::vector<double> tau;
  for (int k : m) tau.push_back(k / rate);
  j["tau_s"] = tau;
  const char* names[] = {"gyro", "accel"};
  for (int s = 0; s < 2; ++s) {
    nlohmann::ordered_json axes = nlohmann::ordered_json::array();
    for (int k = 0; k < 3; ++k) {
      const std::vector<double> x(d.all_imu[3 * s + k].begin() + begin, d.all_imu[3 * s + k].begin() + end);
      axes.push_back(AllanDeviation(x, 1.0 / rate, m));
    }
    j[names[s]] = axes;
  }
  return j;
}

nlohmann::ordered_json TimingJson(const IntervalStats& s) {
  return {{"samples", s.samples},          {"median_s", s.median_s},   {"std_s", s.std_s},
          {"min_s", s.min_s},              {"max_s", s.max_s},         {"jitter_p99_s", s.jitter_p99_s},
          {"gaps_share", s.gaps_share},    {"out_of_order_share", s.out_of_order_share}};
}

const char* CameraKey(CameraId c) { return c == CameraId::kVisible ? "visible" : "thermal"; }

}  // namespace

nlohmann::ordered_json CompareFidelity(const FidelityOptions& o) {
  std::array<DatasetStats, 2> d{Read(o.a, o.span_a, "--span-a"), Read(o.b, o.span_b, "--span-b")};
  nlohmann::ordered_json j;
  for (int i = 0; i < 2; ++i)
    j[i == 0 ? "a" : "b"] = {{"path", d[i].path}, {"span_s", {d[i].span_from_s, d[i].span_to_s}}, {"imu_rate_hz", d[i].imu_rate_hz}};
  // Spectra: per channel, and the sum over axes (whose band rms is `all`).
  std::array<std::array<Spectrum, 6>, 2> psd;
  for (int i = 0; i < 2; ++i)
    for (int c = 0; c < 6; ++c) psd[i][c] = WelchPsd(d[i].imu[c], d[i].imu_rate_hz, kSegment);
  const char* sensors[] = {"gyro", "accel"};
  const char* axes[] = {"x", "y", "z"};
  nlohmann::ordered_json bands = nlohmann::ordered_json::array();
  for (int s : {1, 0}) {
    for (const auto& [lo, hi] : kBands) {
      std::array<double, 2> all{0.0, 0.0};
      for (int k = 0; k < 4; ++k) {
        std::array<double, 2> rms{};
        for (int i = 0; i < 2; ++i) {
          if (k < 3) {
            rms[i] = BandRms(psd[i][3 * s + k], lo, hi);
            all[i] += rms[i] * rms[i];
          } else {
            rms[i] = std::sqrt(all[i]);
          }
        }
        bands.push_back({{"sensor", sensors[s]}, {"axis", k < 3 ? axes[k] : "all"}, {"lo_hz", lo}, {"hi_hz", hi},
                         {"rms_a", rms[0]}, {"rms_b", rms[1]}, {"ratio", rms[0] > 0 ? rms[1] / rms[0] : 0.0}});
      }
    }
  }
  j["imu"]["bands"] = bands;
  for (int i = 0; i < 2; ++i) {
    nlohmann::ordered_json p;
    p["df_hz"] = psd[i][0].df_hz;
    for (int s = 0; s < 2; ++s) {
      std::vector<double> sum(psd[i][0].psd.size(), 0.0);
      for (int k = 0; k < 3; ++k)
        for (std::size_t f = 0; f < sum.size(); ++f) sum[f] += psd[i][3 * s + k].psd[f];
      p[sensors[s]] = sum;
    }
    j["imu"]["psd_all"][i == 0 ? "a" : "b"] = p;
    j["imu"]["allan"][i == 0 ? "a" : "b"] = AllanJson(d[i]);
  }
  for (CameraId c : {CameraId::kVisible, CameraId::kThermal}) {
    for (int i = 0; i < 2; ++i) {
      auto it = d[i].cameras.find(c);
      j["images"][CameraKey(c)][i == 0 ? "a" : "b"] = it == d[i].cameras.end() ? nlohmann::ordered_json() : it->second.Json();
      if (it != d[i].cameras.end())
        j["timing"][CameraKey(c)][i == 0 ? "a" : "b"] = TimingJson(SampleIntervals(it->second.stamps()));
    }
  }
  for (int i = 0; i < 2; ++i) j["timing"]["imu"][i == 0 ? "a" : "b"] = TimingJson(SampleIntervals(d[i].imu_t_ns));
  return j;
}

int RunFidelity(const FidelityOptions& o) {
  if (!o.out_dir.empty()) StagedFolder::RefuseExisting(o.out_dir, "--out");
  const nlohmann::ordered_json j = CompareFidelity(o);
  std::printf("A %s\nB %s\n\nIMU band rms            A            B        B/A\n", o.a.c_str(), o.b.c_str());
  for (const auto& band : j["imu"]["bands"]) {
    if (band["axis"] != "all") continue;
    std::printf("%-5s %5.0f–%-3.0f Hz  %11.4g  %11.4g  %9.3g\n", band["sensor"].get<std::string>().c_str(),
                band["lo_hz"].get<double>(), band["hi_hz"].get<double>(), band["rms_a"].get<double>(),
                band["rms_b"].get<double>(), band["ratio"].get<double>());
  }
  std::printf("\ntiming (IMU)     median dt   jitter p99   gaps\n");
  for (const char* k : {"a", "b"}) {
    const auto& t = j["timing"]["imu"][k];
    std::printf("%s               %8.3f ms  %8.3f ms  %5.1f %%\n", k, 1e3 * t["median_s"].get<double>(),
                1e3 * t["jitter_p99_s"].get<double>(), 100.0 * t["gaps_share"].get<double>());
  }
  for (const char* cam : {"visible", "thermal"}) {
    const auto& c = j["images"][cam];
    if (c["a"].is_null() && c["b"].is_null()) continue;
    std::printf("\n%s            gradient energy   Laplacian var   track median (frames)\n", cam);
    for (const char* k : {"a", "b"}) {
      if (c[k].is_null()) {
        std::printf("%s               (no such camera)\n", k);
        continue;
      }
      std::printf("%s               %12.4g   %12.4g   %8.1f\n", k, c[k]["gradient_energy_median"].get<double>(),
                  c[k]["laplacian_variance_median"].get<double>(), c[k]["track_length_frames"]["median"].get<double>());
    }
  }
  const std::string text = j.dump(1);
  if (!o.json_file.empty()) WriteText(o.json_file, text + "\n");
  if (!o.out_dir.empty()) {
    StagedFolder folder(o.out_dir, "--out");
    WriteText(folder.dir() / "fidelity.json", text + "\n");
    if (!RunPythonScript("fidelity_report.py", {folder.dir().string()}))
      throw std::runtime_error(o.out_dir + ": the fidelity report could not be drawn (tools/fidelity_report.py)");
    folder.Commit();
    std::printf("\n%s/report.html\n", o.out_dir.c_str());
  }
  return 0;
}

}  // namespace murk::cli
