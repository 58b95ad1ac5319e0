// `murk fidelity A B`: the same sensor statistics for two datasets (a real
// EuRoC folder or bag, or a murk `--record` folder), side by side, so a
// simulated sensor can be held against a real one.
//
//   IMU     band rms (1–5, 5–20, 20–50, 50–100 Hz) per sensor and axis and
//           `all` (the root sum of squares over the axes, which compares
//           across mountings), from a Welch PSD with 256-sample Hann
//           windows; the PSDs; the Allan deviation of each dataset's longest
//           static segment (within the span).
//   images  per camera: sharpness (gradient energy, Laplacian variance) and
//           KLT track lengths.  Skipped for a dataset without the camera.
//   timing  sample intervals of each stream: median, jitter, gaps.
//
// Spans are seconds from each dataset's first sample.  Writes fidelity.json
// (to --json FILE, and into --out DIR with report.html and fidelity.png).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

namespace murk::cli {

struct FidelityOptions {
  std::string a, b;
  std::optional<std::pair<double, double>> span_a, span_b;
  std::string json_file;
  std::string out_dir;
};

/// Computes the statistics (the content of fidelity.json).  Throws
/// ConfigError for a dataset that cannot be read or a span with no IMU data.
nlohmann::ordered_json CompareFidelity(const FidelityOptions& options);

/// The command: computes, prints the tables, writes the files; returns the
/// exit code.
int RunFidelity(const FidelityOptions& options);

}  // namespace murk::cli
