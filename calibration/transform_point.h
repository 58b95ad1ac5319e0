// Rigid transforms of points as templates on the scalar, for the Ceres
// problems (ceres::Jet) and plain double alike.  The projection they feed
// is the filter's own (models/camera_model.h: DistortPoint, ProjectPoint).
#pragma once

#include <ceres/rotation.h>

namespace murk::calibration {

/// p_A = R(aa_A_B)·p_B + p_A_B: a point of frame B in frame A, the pose given
/// as an angle-axis aa_A_B[3] (rad) and a translation p_A_B[3].
template <class T>
void TransformPoint(const T* aa_A_B, const T* p_A_B, const T* p_B, T* p_A) {
  ceres::AngleAxisRotatePoint(aa_A_B, p_B, p_A);
  for (int i = 0; i < 3; ++i) p_A[i] += p_A_B[i];
}

/// The inverse: p_B = R(aa_A_B)ᵀ·(p_A − p_A_B).
template <class T>
void InverseTransformPoint(const T* aa_A_B, const T* p_A_B, const T* p_A, T* p_B) {
  const T minus_aa[3] = {-aa_A_B[0], -aa_A_B[1], -aa_A_B[2]};
  const T d[3] = {p_A[0] - p_A_B[0], p_A[1] - p_A_B[1], p_A[2] - p_A_B[2]};
  ceres::AngleAxisRotatePoint(minus_aa, d, p_B);
}

}  // namespace murk::calibration
