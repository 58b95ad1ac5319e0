// Test helper: an EuRoC ASL folder as a murk bag folder (murk.bag, rig.yaml,
// sensor files) through EurocDataset and RosbagRecorder, for the node's
// loopback test.  With --skip-before-truth, data before the ground truth
// begins is left out, as `murk replay` does.
//   euroc_to_bag EUROC_DIR OUT_DIR [--skip-before-truth]
#include <cstdio>
#include <filesystem>
#include <string>

#include "drivers/euroc_dataset.h"
#include "drivers/rosbag_recorder.h"
#include "models/params.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: euroc_to_bag EUROC_DIR OUT_DIR [--skip-before-truth]\n");
    return 1;
  }
  const bool skip = argc > 3 && std::string(argv[3]) == "--skip-before-truth";
  try {
    murk::drivers::EurocDataset euroc(argv[1]);
    std::filesystem::create_directories(argv[2]);
    murk::drivers::RosbagRecorder rec(argv[2], euroc.calibration());
    const auto& gt = euroc.ground_truth();
    for (const auto& g : gt) rec.AddGroundTruth(g);
    int n = 0;
    for (auto m = euroc.Next(); m; m = euroc.Next()) {
      if (skip && !gt.empty() && murk::StampOf(*m) < gt.front().state.t_ns) continue;
      rec.Add(*m);
      ++n;
    }
    rec.Finish();
    std::printf("%d messages, %zu ground truth samples\n", n, gt.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "euroc_to_bag: %s\n", e.what());
    return 2;
  }
  return 0;
}
