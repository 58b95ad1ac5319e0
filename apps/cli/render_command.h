// `murk render SCENARIO --time T --out DIR`: flies the scenario up to T
// (so that auto exposure, dust and the thermal drift have their state), then
// writes both cameras' frames at T:
//   visible.png      8-bit visible image
//   thermal_raw.png  16-bit PNG of the 14-bit thermal counts
//   thermal.png      8-bit AGC view of the thermal image (for people)
//   depth.png        16-bit visible-camera Z depth in mm
//   dust_label.png   255 where the visible image shows dust
//   sheet.png        the images side by side with captions
#pragma once

#include <string>

#include "harness/scenario.h"

namespace murk::cli {

int RenderSnapshot(const Scenario& scenario, double time_s, const std::string& out_dir);

/// Writes an 8-bit or 16-bit image message as PNG; throws on failure.
void WritePng(const std::string& path, const cv::Mat& image);

/// Images side by side, each scaled to `height` rows, with a caption above.
cv::Mat Sheet(const std::vector<std::pair<std::string, cv::Mat>>& panels, int height);

}  // namespace murk::cli
