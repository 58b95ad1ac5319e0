// Corner candidates for new landmarks: FAST corners scored by Shi–Tomasi,
// kept inside the entropy mask, spread over the image by buckets, and the
// best across both cameras.  This is the input of the EKF's feature
// insertion.
//
// FAST needs 8 bits: a 14-bit thermal image goes through the AGC's plateau
// equalisation (models/thermal_agc.h) for detection only; the score is
// taken on that same 8-bit image, so that scores of both spectra compare.
//
// As in ROVIO, corners are detected and scored on the pyramid levels the
// filter tracks its patches on (`first_level`..`last_level`, level l+1 =
// pyrDown(level l), level-0 pixel u is u/2^l on level l): FAST runs on each
// of those levels, and the score is the multilevel Shi–Tomasi value
//   s(u) = λ_min( Σ_l  (1/49) Σ_{7×7 window at u/2^l} [g_x², g_x·g_y; g_x·g_y, g_y²] ),
// with (g_x, g_y) the normalised Sobel gradient of level l (a unit step
// gives 1).  Structure smaller than a level-1 pixel — a dust grain, a hot
// pixel — is averaged away before it can win a bucket; a corner that the
// patch can align on keeps its score.  Candidates closer than
// `min_distance_px` (level 0) to a better one are dropped (the same corner
// found on two levels).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "models/messages.h"
#include "models/params.h"

namespace murk::estimator {

struct CornerParams {
  int fast_threshold{12};       // on the 8-bit detection image
  double min_score{20.0};       // Shi–Tomasi λ_min (8-bit units²)
  int bucket_cols{8};
  int bucket_rows{6};
  int per_bucket{3};
  int max_candidates{40};       // across both cameras
  int border_px{8};             // patches must fit
  int first_level{1};           // pyramid levels of detection and scoring (ROVIO: 1..2)
  int last_level{2};
  double min_distance_px{8.0};  // between candidates of one camera, level-0 pixels

  template <class V>
  void Visit(V& v) {
    v("fast_threshold", fast_threshold, InRange(1, 255));
    v("min_score", min_score, NonNegative());
    v("bucket_cols", bucket_cols, InRange(1, 64));
    v("bucket_rows", bucket_rows, InRange(1, 64));
    v("per_bucket", per_bucket, InRange(1, 1000));
    v("max_candidates", max_candidates, InRange(1, 10000));
    v("border_px", border_px, InRange(0, 64));
    v("first_level", first_level, InRange(0, 4));
    v("last_level", last_level, InRange(0, 4));
    v("min_distance_px", min_distance_px, NonNegative());
  }
};

struct CornerCandidate {
  CameraId camera{CameraId::kVisible};
  cv::Point2f uv;      // pixel (OpenCV convention)
  double score{0.0};   // multilevel Shi–Tomasi λ_min on the detection image
};

/// The 8-bit image FAST and the Shi–Tomasi score see: 8-bit input unchanged,
/// raw 14/16-bit thermal counts through the AGC (models/thermal_agc.h).
cv::Mat DetectionImage(const cv::Mat& image);

/// The multilevel Shi–Tomasi score s(u) at level-0 pixels `uv` of an 8-bit
/// image, over levels params.first_level..last_level; 0 where a level's
/// window does not fit.
std::vector<double> ShiTomasiScores(const cv::Mat& image8, const std::vector<cv::Point2f>& uv,
                                    const CornerParams& params);

/// FAST corners of one camera's image inside `mask` (CV_8U, 255 = allowed),
/// scored, at most per_bucket per bucket, best first.
std::vector<CornerCandidate> DetectCorners(const cv::Mat& image, const cv::Mat& mask,
                                           const CornerParams& params, CameraId camera);

/// The best `max_candidates` of several cameras' candidates, best first.
std::vector<CornerCandidate> BestAcrossCameras(const std::vector<std::vector<CornerCandidate>>& per_camera,
                                               const CornerParams& params);

}  // namespace murk::estimator
