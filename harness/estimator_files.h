// A run folder's text files, and the rows of the filter's files, for every
// run that has a filter (a simulated flight: harness/estimator_run.h; a
// replay: harness/replay.h):
//   estimate.tum, groundtruth.tum  TUM trajectories: t [s] x y z qx qy qz qw
//   estimator.csv                  one row per processed image (docs/estimator.md)
//   tracks.csv                     every landmark's track length
//   frames/                        sample frames and their entropy masks
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "estimator/ekf.h"
#include "models/output_folder.h"
#include "harness/estimator_score.h"

namespace murk {

/// estimate.tum, estimator.csv and estimator.log of a run folder, written
/// as the session runs: a sink added after the score whose errors the
/// csv's rows carry.
class EstimatorFiles : public estimator::SessionSink {
 public:
  EstimatorFiles(const std::filesystem::path& folder, const EstimatorScore& score);

  void OnEstimate(const Odometry& estimate, const estimator::Ekf& filter) override;
  void OnEvent(const estimator::FilterEvent& event) override;
  void OnReport(const estimator::FrameReport& report, const estimator::Ekf& filter) override;

  /// estimator.log, for a host's own lines (a flight's safety monitor).
  std::FILE* log() { return log_.get(); }
  /// Flushes and closes the files.
  void Close();

 private:
  const EstimatorScore& score_;
  File tum_, csv_, log_;
};

void WriteTumHeader(std::FILE* f);
void WriteTumRow(std::FILE* f, std::int64_t t_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q);

void WriteEstimatorCsvHeader(std::FILE* f);
/// `error_m` and `nees` against the truth, NaN where there is none.
void WriteEstimatorCsvRow(std::FILE* f, const estimator::FrameReport& r, double error_m, double nees);

/// tracks.csv: "camera,id,frames", a row per landmark; returns the track
/// lengths (frames), in the rows' order.
std::vector<double> WriteTracksCsv(const std::filesystem::path& path, const std::vector<estimator::TrackRecord>& tracks);

/// A sample frame, `frames_dir`/<camera>_<t>.png (t in seconds, %08.3f:
/// tools/report.py reads the name), and its mask as mask_<camera>_<t>.png
/// unless `mask` is empty.
void WriteSampleFrame(const std::filesystem::path& frames_dir, CameraId camera, double t_s, const cv::Mat& view,
                      const cv::Mat& mask);

}  // namespace murk
