#include "apps/cli/render_command.h"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "harness/flight_loop.h"
#include "sim/image_view.h"

namespace murk::cli {
namespace fs = std::filesystem;

void WritePng(const std::string& path, const cv::Mat& image) {
  if (!cv::imwrite(path, image)) throw std::runtime_error(path + ": cannot write");
}

cv::Mat Sheet(const std::vector<std::pair<std::string, cv::Mat>>& panels, int height) {
  std::vector<cv::Mat> columns;
  for (const auto& [caption, img] : panels) {
    cv::Mat bgr, scaled;
    if (img.channels() == 1) cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
    else bgr = img;
    cv::resize(bgr, scaled, cv::Size(img.cols * height / img.rows, height), 0, 0, cv::INTER_AREA);
    cv::Mat panel(height + 34, scaled.cols, CV_8UC3, cv::Scalar(255, 255, 255));
    scaled.copyTo(panel(cv::Rect(0, 34, scaled.cols, height)));
    cv::putText(panel, caption, cv::Point(8, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    columns.push_back(panel);
    columns.push_back(cv::Mat(height + 34, 6, CV_8UC3, cv::Scalar(255, 255, 255)));
  }
  columns.pop_back();
  cv::Mat sheet;
  cv::hconcat(columns, sheet);
  return sheet;
}

int RenderSnapshot(const Scenario& scenario, double time_s, const std::string& out_dir) {
  if (!scenario.params.HasCameras())
    throw ConfigError(scenario.file + ": sensors.rig: the scenario has no cameras to render");
  if (fs::exists(out_dir)) throw ConfigError("--out " + out_dir + ": already exists (not overwritten)");
  FlightLoop loop(scenario);
  const std::int64_t until = ToNanoseconds(time_s);
  while (loop.time_ns() < until && !loop.done()) loop.Step();
  sim::CameraSystem& cams = *loop.cameras();

  const fs::path partial = out_dir + ".partial";
  fs::create_directories(partial);
  std::vector<std::pair<std::string, cv::Mat>> panels;
  char caption[160];
  if (cams.visible_enabled()) {
    const sim::CameraFrame v = cams.CaptureVisible(loop.world());
    const cv::Mat visible = sim::ViewOf(v.image);
    WritePng((partial / "visible.png").string(), visible);
    cv::Mat depth_mm;
    v.depth_m.convertTo(depth_mm, CV_16U, 1000.0);
    WritePng((partial / "depth.png").string(), depth_mm);
    WritePng((partial / "dust_label.png").string(), v.dust_label);
    std::snprintf(caption, sizeof caption, "visible  t=%.2f s  exposure x gain %.1f", time_s,
                  cams.visible()->exposure_gain());
    panels.emplace_back(caption, visible);
    cv::Mat depth_view;
    cv::Mat clipped = cv::min(v.depth_m, 20.0f);
    clipped.convertTo(depth_view, CV_8U, 255.0 / 20.0);
    cv::applyColorMap(255 - depth_view, depth_view, cv::COLORMAP_VIRIDIS);
    panels.emplace_back("depth (0-20 m)", depth_view);
    panels.emplace_back("dust label", v.dust_label);
  }
  if (cams.thermal_enabled()) {
    const sim::CameraFrame t = cams.CaptureThermal(loop.world());
    const cv::Mat raw = sim::AsMat(t.image);
    WritePng((partial / "thermal_raw.png").string(), raw);
    const cv::Mat view = sim::ViewOf(t.image);
    WritePng((partial / "thermal.png").string(), view);
    double lo, hi;
    cv::minMaxLoc(raw, &lo, &hi);
    std::snprintf(caption, sizeof caption, "thermal (AGC)  counts %.0f-%.0f%s", lo, hi,
                  t.image.frozen ? "  FFC" : "");
    panels.insert(panels.begin() + (panels.empty() ? 0 : 1), {caption, view});
  }
  WritePng((partial / "sheet.png").string(), Sheet(panels, 360));
  fs::rename(partial, out_dir);
  std::printf("%s/sheet.png\n", out_dir.c_str());
  return 0;
}

}  // namespace murk::cli
