// The suite's short flights fly both cameras at half resolution (a quarter
// of the pixels: the same scene, the same lenses, four times cheaper): the
// overlay tests/data/half_resolution.yaml, as a --set-file override.
#pragma once

#include <string>
#include <vector>

namespace murk {

inline std::vector<std::string> HalfResolutionCameras() {
  return {"@" + std::string(MURK_SOURCE_DIR) + "/tests/data/half_resolution.yaml"};
}

}  // namespace murk
