#include "calibration/image_set.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "models/params.h"

namespace murk::calibration {
namespace fs = std::filesystem;
namespace {

bool AllDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Numeric stems in numeric order ("2" before "10"), then the rest by name.
bool KeyOrder(const ImageFile& a, const ImageFile& b) {
  const bool na = AllDigits(a.key), nb = AllDigits(b.key);
  if (na && nb && a.key.size() != b.key.size()) return a.key.size() < b.key.size();
  if (na != nb) return na;
  return a.key < b.key;
}

std::vector<ImageFile> ReadDataCsv(const fs::path& folder) {
  const fs::path csv = folder / "data.csv";
  std::ifstream in(csv);
  if (!in) throw ConfigError(csv.string() + ": cannot read");
  std::vector<ImageFile> images;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::size_t comma = line.find(',');
    std::string stamp = line.substr(0, comma), name = comma == std::string::npos ? "" : line.substr(comma + 1);
    name.erase(0, name.find_first_not_of(' '));
    if (!AllDigits(stamp) || name.empty())
      throw ConfigError(csv.string() + ":" + std::to_string(number) + ": expected 'timestamp [ns],filename'");
    const fs::path image = folder / "data" / name;
    if (!fs::exists(image)) throw ConfigError(csv.string() + ":" + std::to_string(number) + ": " + image.string() + ": no such file");
    images.push_back({stamp, image.string(), std::stoll(stamp)});
  }
  return images;
}

}  // namespace

cv::Mat ReadGrey8(const std::string& path) {
  const cv::Mat raw = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (raw.empty() || raw.type() != CV_16UC1) return cv::imread(path, cv::IMREAD_GRAYSCALE);
  return StretchToGrey8(raw);
}

cv::Mat StretchToGrey8(const cv::Mat& raw) {
  if (raw.type() != CV_16UC1) throw std::logic_error("calibration::StretchToGrey8: expected a 16-bit grey image");
  // Quantiles from the histogram of the 16-bit counts.
  std::vector<int> histogram(65536, 0);
  for (int r = 0; r < raw.rows; ++r)
    for (int c = 0; c < raw.cols; ++c) ++histogram[raw.at<uint16_t>(r, c)];
  const auto quantile = [&](double q) {
    const double want = q * raw.total();
    double sum = 0;
    for (int v = 0; v < 65536; ++v)
      if ((sum += histogram[static_cast<std::size_t>(v)]) >= want) return v;
    return 65535;
  };
  const int lo = quantile(0.005), hi = std::max(quantile(0.995), lo + 1);
  cv::Mat grey;
  raw.convertTo(grey, CV_8U, -255.0 / (hi - lo), 255.0 * hi / (hi - lo));  // hi → 0, lo → 255, saturated beyond
  return grey;
}

std::string CameraFolder(const std::string& dataset, const std::string& camera) {
  const fs::path mav0 = fs::path(dataset) / "mav0" / camera;
  return (fs::is_directory(mav0) ? mav0 : fs::path(dataset) / camera).string();
}

std::vector<ImageFile> ListImages(const std::string& dataset, const std::string& camera) {
  if (!fs::is_directory(dataset)) throw ConfigError(dataset + ": no such dataset folder");
  const fs::path folder = CameraFolder(dataset, camera);
  if (!fs::is_directory(folder))
    throw ConfigError(dataset + ": no folder " + camera + " (nor mav0/" + camera + ") with the camera's images");
  std::vector<ImageFile> images;
  if (fs::exists(folder / "data.csv")) {
    images = ReadDataCsv(folder);
  } else {
    for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (e.is_regular_file() && (ext == ".jpg" || ext == ".jpeg" || ext == ".png"))
        images.push_back({e.path().stem().string(), e.path().string(), std::nullopt});
    }
    std::sort(images.begin(), images.end(), KeyOrder);
  }
  if (images.empty()) throw ConfigError(folder.string() + ": no images (*.jpg, *.png, or data.csv and data/)");
  return images;
}

}  // namespace murk::calibration
