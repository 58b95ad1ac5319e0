// Feature management: which landmarks the state holds.  Insertion from the
// entropy-mask corner candidates (docs/entropy_mask.md), removal, and each
// landmark's track (its patch, failures and good updates).
//
// Insertion, per frame of camera c: c's entropy mask is updated (every
// frame, so its temporal window stays full); when slots are free (and the
// pool is not busy, `detect_free_fraction`), corners inside the mask and
// `min_feature_distance_px` away from c's landmarks are ranked with the
// other camera's candidates of its last frame (BestAcrossCameras), and c's
// share of the best fills at most `max_landmarks_per_camera` − (what c
// holds) free slots.  A new landmark: the corner's ray as bearing, the
// median ρ of c's landmarks (`initial_inverse_depth` if none), prior σ
// `initial_bearing_sigma_px`/f_x and `initial_inverse_depth_sigma`.
//
// Removal: after `max_failures` consecutive refused updates, when it left
// the image, or when ρ leaves [`min_inverse_depth`, `max_inverse_depth`].
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "estimator/ekf_params.h"
#include "estimator/ekf_state.h"
#include "estimator/entropy_mask.h"
#include "estimator/feature_candidates.h"
#include "estimator/patch.h"
#include "estimator/photometric_update.h"
#include "models/camera_model.h"

namespace murk::estimator {

/// A landmark's track: the patch it is measured with, and its record.
struct Track {
  PatchView view;
  int failures{0};  // consecutive refused updates
  int updates{0};   // good updates since insertion
};

/// A landmark's track length: the frames of its camera on which it was
/// measured (good updates), from insertion to removal.
struct TrackRecord {
  int camera{0};
  long id{0};
  int frames{0};
};

class FeatureManager {
 public:
  FeatureManager(const EkfParams& params, const std::array<CameraModel, kCameras>& models,
                 const EntropyMaskConfig& mask, const CornerParams& corners);

  /// Inserts camera c's new landmarks from this frame into x and P (above),
  /// each correlated with c's time offset through its pixel velocity at the
  /// body rate `omega_B` (ω_m − b̂_g; InsertLandmarkCovariance); returns how many.
  int Insert(int camera, const cv::Mat& image, const ImagePyramid& pyramid, const Eigen::Vector3d& omega_B,
             FilterState& x, Eigen::MatrixXd& P);
  /// Books an update's outcome: a refused update counts a failure (removal
  /// after max_failures), a good one resets them and counts, a landmark that
  /// left the image or got an impossible ρ is removed.
  void Record(int slot, UpdateOutcome outcome, FilterState& x, Eigen::MatrixXd& P);
  /// Frees a slot: x inactive, P's rows and columns zero, the track cleared.
  void Remove(int slot, FilterState& x, Eigen::MatrixXd& P);
  /// Removes camera c's landmarks and forgets its candidates.
  void DropCamera(int camera, FilterState& x, Eigen::MatrixXd& P);
  void RemoveAll(FilterState& x, Eigen::MatrixXd& P);

  const Track& track(int slot) const { return tracks_[static_cast<std::size_t>(slot)]; }
  /// Active landmarks with at least `established_updates` good updates.
  int Established(const FilterState& x) const;
  int inserted_total(int camera) const { return inserted_total_[static_cast<std::size_t>(camera)]; }
  /// Every landmark's track so far, in insertion order within the removed
  /// ones and then the active ones (their length up to now).
  std::vector<TrackRecord> TrackRecords(const FilterState& x) const;
  /// Camera c's entropy mask of its latest frame (EntropyMask::PixelMask at
  /// the camera's size: 255 where features may be taken); empty before its
  /// first frame.
  cv::Mat MaskImage(int camera) const;

 private:
  EkfParams params_;
  std::array<CameraModel, kCameras> models_;
  CornerParams corners_;
  std::array<EntropyMaskTracker, kCameras> masks_;
  std::array<EntropyMask, kCameras> last_masks_;
  std::array<std::vector<CornerCandidate>, kCameras> last_candidates_;
  std::vector<Track> tracks_;  // per slot
  std::vector<TrackRecord> ended_tracks_;
  std::array<int, kCameras> inserted_total_{};
  long next_landmark_id_{0};
};

}  // namespace murk::estimator
