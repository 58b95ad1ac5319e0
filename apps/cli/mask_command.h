// `murk mask SCENARIO --time T --out DIR`: flies the scenario up to T with
// the entropy mask running on every frame of both cameras (so the temporal
// window is full), then writes
//   mask_visible.png, mask_thermal.png  the last frame with green boxes on
//       usable regions, red boxes on regions rejected by the temporal window,
//       and the corner candidates (yellow: kept by the mask; grey: the
//       unmasked baseline's that the mask removed; magenta cross: made by
//       the dust)
//   mask.json  per camera, with and without the mask, over the frames of
//       the temporal window: region counts, the fraction of corner
//       candidates on dust pixels (the renderer's label, within a pixel)
//       and the fraction the dust made (their score on the frame's
//       dust-free twin is below half: sim::CameraFrame::dust_free); the
//       same corner figures over every frame up to T under "flight"
#pragma once

#include <string>

#include "harness/scenario.h"

namespace murk::cli {

int MaskSnapshot(const Scenario& scenario, double time_s, const std::string& out_dir);

}  // namespace murk::cli
