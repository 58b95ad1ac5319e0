#include "apps/cli/mask_command.h"

#include <algorithm>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "estimator/entropy_mask.h"
#include "estimator/feature_candidates.h"
#include "harness/flight_loop.h"
#include "sim/image_view.h"
#include "apps/cli/render_command.h"

namespace murk::cli {
namespace fs = std::filesystem;
namespace {

struct FrameCounts {
  int masked{0}, masked_on_dust{0}, masked_dust_caused{0};
  int unmasked{0}, unmasked_on_dust{0}, unmasked_dust_caused{0};
  FrameCounts& operator+=(const FrameCounts& o) {
    masked += o.masked;
    masked_on_dust += o.masked_on_dust;
    masked_dust_caused += o.masked_dust_caused;
    unmasked += o.unmasked;
    unmasked_on_dust += o.unmasked_on_dust;
    unmasked_dust_caused += o.unmasked_dust_caused;
    return *this;
  }
};

// The corner counts of some frames and their dust shares.
nlohmann::ordered_json DustFigures(const FrameCounts& sum) {
  auto fraction = [](int part, int all) { return all ? static_cast<double>(part) / all : 0.0; };
  return {{"corners_masked", sum.masked},
          {"corners_unmasked", sum.unmasked},
          {"dust_corners_masked", sum.masked_on_dust},
          {"dust_corners_unmasked", sum.unmasked_on_dust},
          {"dust_corner_fraction_masked", fraction(sum.masked_on_dust, sum.masked)},
          {"dust_corner_fraction_unmasked", fraction(sum.unmasked_on_dust, sum.unmasked)},
          {"dust_caused_corners_masked", sum.masked_dust_caused},
          {"dust_caused_corners_unmasked", sum.unmasked_dust_caused},
          {"dust_caused_fraction_masked", fraction(sum.masked_dust_caused, sum.masked)},
          {"dust_caused_fraction_unmasked", fraction(sum.unmasked_dust_caused, sum.unmasked)}};
}

int OnDust(const std::vector<estimator::CornerCandidate>& corners, const cv::Mat& dust_label) {
  int n = 0;
  for (const auto& c : corners) {
    const int x = static_cast<int>(std::lround(c.uv.x)), y = static_cast<int>(std::lround(c.uv.y));
    bool dust = false;  // within one pixel: the corner of a speckle sits at its edge
    for (int dy = -1; dy <= 1 && !dust; ++dy)
      for (int dx = -1; dx <= 1 && !dust; ++dx) {
        const int u = x + dx, v = y + dy;
        dust = u >= 0 && v >= 0 && u < dust_label.cols && v < dust_label.rows && dust_label.at<std::uint8_t>(v, u);
      }
    n += dust;
  }
  return n;
}

// Which corners the dust made: on the frame's dust-free twin (same
// exposure and noise, no grains) their score is less than half of what it
// is, s_free(u) < ½·s(u).  Unlike OnDust, this neither counts a scene
// corner that a grain happens to lie on nor misses a dust corner beside its
// label.  All false without a twin (no dust in the air).
std::vector<bool> DustCaused(const std::vector<estimator::CornerCandidate>& corners, const cv::Mat& dust_free8,
                             const estimator::CornerParams& params) {
  std::vector<bool> caused(corners.size(), false);
  if (dust_free8.empty()) return caused;
  std::vector<cv::Point2f> uv;
  for (const auto& c : corners) uv.push_back(c.uv);
  const std::vector<double> free_score = estimator::ShiTomasiScores(dust_free8, uv, params);
  for (std::size_t i = 0; i < corners.size(); ++i) caused[i] = free_score[i] < 0.5 * corners[i].score;
  return caused;
}

int Count(const std::vector<bool>& flags) { return static_cast<int>(std::count(flags.begin(), flags.end(), true)); }

struct CameraState {
  CameraState(const estimator::EntropyMaskParams& mask_params, bool enabled)
      : tracker(mask_params, enabled), params(mask_params) {}
  estimator::EntropyMaskTracker tracker;
  estimator::EntropyMaskParams params;
  std::deque<FrameCounts> window;
  FrameCounts flight;  // every frame up to T
  estimator::EntropyMask last_mask;
  std::vector<estimator::CornerCandidate> last_masked, last_unmasked;
  std::vector<bool> last_masked_caused, last_unmasked_caused;
  Image last_image;
  int frames{0};
};

cv::Mat Draw(const CameraState& s) {
  cv::Mat bgr;
  cv::cvtColor(sim::ViewOf(s.last_image), bgr, cv::COLOR_GRAY2BGR);
  const auto& m = s.last_mask;
  for (int r = 0; r < m.spatial.rows; ++r)
    for (int c = 0; c < m.spatial.cols; ++c) {
      const int i = r * m.spatial.cols + c;
      const cv::Rect rect = m.spatial.Region(c, r, bgr.size());
      const cv::Rect inner(rect.x + 2, rect.y + 2, rect.width - 4, rect.height - 4);
      if (m.usable[i]) cv::rectangle(bgr, inner, cv::Scalar(0, 220, 0), 2);
      if (m.rejected[i]) cv::rectangle(bgr, inner, cv::Scalar(0, 0, 255), 2);
    }
  for (const auto& c : s.last_unmasked) cv::circle(bgr, c.uv, 4, cv::Scalar(160, 160, 160), 1, cv::LINE_AA);
  for (const auto& c : s.last_masked) cv::circle(bgr, c.uv, 4, cv::Scalar(0, 230, 255), 2, cv::LINE_AA);
  const cv::Scalar magenta(255, 0, 255);  // made by the dust
  for (std::size_t i = 0; i < s.last_unmasked.size(); ++i)
    if (s.last_unmasked_caused[i]) cv::drawMarker(bgr, s.last_unmasked[i].uv, magenta, cv::MARKER_CROSS, 13, 1);
  for (std::size_t i = 0; i < s.last_masked.size(); ++i)
    if (s.last_masked_caused[i]) cv::drawMarker(bgr, s.last_masked[i].uv, magenta, cv::MARKER_CROSS, 13, 2);
  return bgr;
}

}  // namespace

int MaskSnapshot(const Scenario& scenario, double time_s, const std::string& out_dir) {
  if (!scenario.params.HasCameras())
    throw ConfigError(scenario.file + ": sensors.rig: the scenario has no cameras to mask");
  if (fs::exists(out_dir)) throw ConfigError("--out " + out_dir + ": already exists (not overwritten)");
  const estimator::EstimatorParams& ep = scenario.params.estimator;
  const bool enabled = ep.entropy_mask.enabled;
  std::map<CameraId, CameraState> cams;
  cams.emplace(CameraId::kVisible, CameraState(ep.entropy_mask.visible, enabled));
  cams.emplace(CameraId::kThermal, CameraState(ep.entropy_mask.thermal, enabled));
  FlightLoop loop(scenario);
  loop.cameras()->set_dust_free_twins(true);
  const std::int64_t until = ToNanoseconds(time_s);
  while (loop.time_ns() < until && !loop.done()) {
    for (const sim::CameraFrame& f : loop.Step().frames) {
      CameraState& s = cams.at(f.image.camera);
      const cv::Mat image = sim::AsMat(f.image);
      s.last_mask = s.tracker.Update(image);
      s.last_masked = estimator::DetectCorners(image, s.last_mask.PixelMask(image.size()), ep.corners, f.image.camera);
      s.last_unmasked = estimator::DetectCorners(image, cv::Mat(), ep.corners, f.image.camera);
      const cv::Mat dust_free8 =
          f.dust_free.data.empty() ? cv::Mat() : estimator::DetectionImage(sim::AsMat(f.dust_free));
      s.last_masked_caused = DustCaused(s.last_masked, dust_free8, ep.corners);
      s.last_unmasked_caused = DustCaused(s.last_unmasked, dust_free8, ep.corners);
      s.window.push_back({static_cast<int>(s.last_masked.size()), OnDust(s.last_masked, f.dust_label),
                          Count(s.last_masked_caused), static_cast<int>(s.last_unmasked.size()),
                          OnDust(s.last_unmasked, f.dust_label), Count(s.last_unmasked_caused)});
      s.flight += s.window.back();
      while (static_cast<int>(s.window.size()) > s.params.window_frames) s.window.pop_front();
      s.last_image = f.image;
      ++s.frames;
    }
  }

  const fs::path partial = out_dir + ".partial";
  fs::create_directories(partial);
  nlohmann::ordered_json j;
  for (auto& [camera, s] : cams) {
    const std::string name = NameOf(camera);
    if (s.frames == 0) continue;
    WritePng((partial / ("mask_" + name + ".png")).string(), Draw(s));
    FrameCounts sum;
    for (const auto& w : s.window) sum += w;
    j[name] = {{"mask_enabled", enabled},
               {"frames", s.frames},
               {"window_frames", static_cast<int>(s.window.size())},
               {"regions", static_cast<int>(s.last_mask.usable.size())},
               {"candidate_regions", s.last_mask.candidate_count()},
               {"usable_regions", s.last_mask.usable_count()},
               {"rejected_regions", s.last_mask.rejected_count()}};
    j[name].update(DustFigures(sum));
    j[name]["flight"] = DustFigures(s.flight);
  }
  std::ofstream(partial / "mask.json") << j.dump(2) << "\n";
  fs::rename(partial, out_dir);
  std::printf("%s\n", j.dump(2).c_str());
  return 0;
}

}  // namespace murk::cli
