#include "sim/image_view.h"

#include "models/thermal_agc.h"

namespace murk::sim {

cv::Mat AsMat(const Image& image) {
  const int type = image.format == Image::Format::kMono16 ? CV_16U : CV_8U;
  return cv::Mat(image.height, image.width, type, const_cast<std::uint8_t*>(image.data.data()));
}

cv::Mat ViewOf(const Image& image) {
  if (image.format == Image::Format::kMono16) {
    cv::Mat view(image.height, image.width, CV_8U);
    PlateauEqualise(reinterpret_cast<const std::uint16_t*>(image.data.data()), view.total(), view.ptr<std::uint8_t>());
    return view;
  }
  return AsMat(image).clone();
}

}  // namespace murk::sim
