// Images for people: the 8-bit view of a camera frame (the visible image as
// it is, the thermal one through the AGC of models/thermal_agc.h, which is
// also what the estimator's corner detector sees; its update uses raw counts).
#pragma once

#include <opencv2/core.hpp>

#include "models/messages.h"

namespace murk::sim {

/// The raw pixels of an image message as a cv::Mat header (no copy).
cv::Mat AsMat(const Image& image);

/// 8-bit view: visible as is, thermal by plateau equalisation.
cv::Mat ViewOf(const Image& image);

}  // namespace murk::sim
