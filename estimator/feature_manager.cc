#include "estimator/feature_manager.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "estimator/state_helper.h"

namespace murk::estimator {

FeatureManager::FeatureManager(const EkfParams& params, const std::array<CameraModel, kCameras>& models,
                               const EntropyMaskConfig& mask, const CornerParams& corners)
    : params_(params),
      models_(models),
      corners_(corners),
      masks_{EntropyMaskTracker(mask.visible, mask.enabled), EntropyMaskTracker(mask.thermal, mask.enabled)},
      tracks_(static_cast<std::size_t>(params.max_landmarks)) {}

int FeatureManager::Insert(int camera, const cv::Mat& image, const ImagePyramid& pyramid,
                           const Eigen::Vector3d& omega_B, FilterState& x, Eigen::MatrixXd& P) {
  const CameraModel& model = models_[static_cast<std::size_t>(camera)];
  const EkfCameraParams& cam = CameraParamsOf(params_, camera);
  std::vector<CornerCandidate>& candidates = last_candidates_[static_cast<std::size_t>(camera)];
  EntropyMask& mask = last_masks_[static_cast<std::size_t>(camera)];
  mask = masks_[static_cast<std::size_t>(camera)].Update(image);  // every frame: the temporal window
  std::vector<int> free_slots, own;
  std::vector<double> rhos;
  for (int i = 0; i < params_.max_landmarks; ++i) {
    const LandmarkState& l = x.landmarks[static_cast<std::size_t>(i)];
    if (!l.active) {
      free_slots.push_back(i);
    } else if (l.camera == camera) {
      own.push_back(i);
      rhos.push_back(l.rho);
    }
  }
  // Corners only when enough of the pool is free (or the camera has none):
  // the detector costs more than the mask, and landmarks come in batches.
  // The camera may fill at most its share (its cap less what it holds).
  const bool pool_busy =
      static_cast<double>(free_slots.size()) < params_.detect_free_fraction * params_.max_landmarks && !rhos.empty();
  const int own_room = std::max(0, params_.max_landmarks_per_camera - static_cast<int>(own.size()));
  if (static_cast<int>(free_slots.size()) > own_room) free_slots.resize(static_cast<std::size_t>(own_room));
  if (free_slots.empty() || pool_busy) {
    candidates.clear();
    return 0;
  }
  cv::Mat allowed = mask.PixelMask(image.size());
  for (int i : own) {
    Eigen::Vector2d uv;
    if (model.Project(x.landmarks[static_cast<std::size_t>(i)].bearing(), &uv))
      cv::circle(allowed, cv::Point(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y()))),
                 static_cast<int>(cam.min_feature_distance_px), cv::Scalar(0), cv::FILLED);
  }
  candidates = DetectCorners(image, allowed, corners_, kCameraIds[static_cast<std::size_t>(camera)]);
  std::vector<CornerCandidate> ranked = BestAcrossCameras({last_candidates_[0], last_candidates_[1]}, corners_);
  if (ranked.size() > free_slots.size()) ranked.resize(free_slots.size());
  double rho0 = params_.initial_inverse_depth;
  if (!rhos.empty()) {
    std::nth_element(rhos.begin(), rhos.begin() + static_cast<std::ptrdiff_t>(rhos.size() / 2), rhos.end());
    rho0 = rhos[rhos.size() / 2];
  }
  const double sigma_bearing = params_.initial_bearing_sigma_px / model.intrinsics().fx;
  const CameraMotion motion = CameraMotionOf(x, camera, omega_B);
  std::size_t next_free = 0;
  std::vector<cv::Point2f> taken;
  const double d2_min = cam.min_feature_distance_px * cam.min_feature_distance_px;
  int inserted = 0;
  for (const auto& c : ranked) {
    if (IndexOf(c.camera) != camera) continue;
    bool near = false;  // keep new landmarks apart from each other too
    for (const auto& q : taken) near = near || (c.uv.x - q.x) * (c.uv.x - q.x) + (c.uv.y - q.y) * (c.uv.y - q.y) < d2_min;
    if (near) continue;
    const int slot = free_slots[next_free];
    Track track;
    if (!ExtractPatch(pyramid, Eigen::Vector2d(c.uv.x, c.uv.y), params_.patch, &track.view.patch)) continue;
    CameraPose(x, camera, &track.view.R_W_C0, &track.view.p_W_C0);
    LandmarkState l;
    l.active = true;
    l.camera = camera;
    l.id = ++next_landmark_id_;
    SetBearing(l, model.Unproject(Eigen::Vector2d(c.uv.x, c.uv.y)));
    l.rho = rho0;
    x.landmarks[static_cast<std::size_t>(slot)] = l;
    tracks_[static_cast<std::size_t>(slot)] = std::move(track);
    // The bearing's sensitivity to the time offset, a = (∂u/∂δμ)⁻¹·u̇.
    Eigen::Vector2d uv, d_mu_d_td = Eigen::Vector2d::Zero();
    Eigen::Matrix2d d_uv_d_mu;
    if (ProjectLandmark(model, l, &uv, &d_uv_d_mu) && std::abs(d_uv_d_mu.determinant()) > 1e-9)
      d_mu_d_td = d_uv_d_mu.inverse() * PixelVelocity(model, l, motion.omega_C, motion.v_C);
    InsertLandmarkCovariance(slot, sigma_bearing, params_.initial_inverse_depth_sigma, TimeOffsetIndex(camera),
                             d_mu_d_td, P);
    taken.push_back(c.uv);
    ++inserted;
    ++next_free;
  }
  inserted_total_[static_cast<std::size_t>(camera)] += inserted;
  // Taken candidates are not offered again by the next frame of the other camera.
  candidates.clear();
  return inserted;
}

void FeatureManager::Record(int slot, UpdateOutcome outcome, FilterState& x, Eigen::MatrixXd& P) {
  Track& track = tracks_[static_cast<std::size_t>(slot)];
  switch (outcome) {
    case UpdateOutcome::kLeftImage:
      Remove(slot, x, P);
      return;
    case UpdateOutcome::kRejected:
      if (++track.failures >= params_.max_failures) Remove(slot, x, P);
      return;
    case UpdateOutcome::kUpdated: {
      track.failures = 0;
      ++track.updates;
      const double rho = x.landmarks[static_cast<std::size_t>(slot)].rho;
      if (!(rho >= params_.min_inverse_depth && rho <= params_.max_inverse_depth)) Remove(slot, x, P);
      return;
    }
  }
}

void FeatureManager::Remove(int slot, FilterState& x, Eigen::MatrixXd& P) {
  LandmarkState& l = x.landmarks[static_cast<std::size_t>(slot)];
  if (l.active) ended_tracks_.push_back({l.camera, l.id, tracks_[static_cast<std::size_t>(slot)].updates});
  l.active = false;
  RemoveLandmarkCovariance(slot, P);
  tracks_[static_cast<std::size_t>(slot)] = Track{};
}

void FeatureManager::DropCamera(int camera, FilterState& x, Eigen::MatrixXd& P) {
  for (int i = 0; i < params_.max_landmarks; ++i)
    if (x.landmarks[static_cast<std::size_t>(i)].active && x.landmarks[static_cast<std::size_t>(i)].camera == camera)
      Remove(i, x, P);
  last_candidates_[static_cast<std::size_t>(camera)].clear();
}

void FeatureManager::RemoveAll(FilterState& x, Eigen::MatrixXd& P) {
  for (int i = 0; i < params_.max_landmarks; ++i) Remove(i, x, P);
}

std::vector<TrackRecord> FeatureManager::TrackRecords(const FilterState& x) const {
  std::vector<TrackRecord> records = ended_tracks_;
  for (int i = 0; i < params_.max_landmarks; ++i) {
    const LandmarkState& l = x.landmarks[static_cast<std::size_t>(i)];
    if (l.active) records.push_back({l.camera, l.id, tracks_[static_cast<std::size_t>(i)].updates});
  }
  return records;
}

int FeatureManager::Established(const FilterState& x) const {
  int established = 0;
  for (int i = 0; i < params_.max_landmarks; ++i)
    established += x.landmarks[static_cast<std::size_t>(i)].active &&
                   tracks_[static_cast<std::size_t>(i)].updates >= params_.established_updates;
  return established;
}

cv::Mat FeatureManager::MaskImage(int camera) const {
  const EntropyMask& mask = last_masks_[static_cast<std::size_t>(camera)];
  if (mask.usable.empty()) return {};
  const CameraIntrinsics& k = models_[static_cast<std::size_t>(camera)].intrinsics();
  return mask.PixelMask(cv::Size(k.width, k.height));
}

}  // namespace murk::estimator
