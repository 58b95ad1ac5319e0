// The camera models a calibration estimates, as templates on the scalar so
// that Ceres differentiates them automatically (ceres::Jet) and plain code
// calls them with double.
//
// Camera frame C: x right, y down, z forward.  A point p_C = (X, Y, Z),
// Z > 0, has normalised coordinates (x, y) = (X/Z, Y/Z), r² = x² + y², and
// pixel (u, v) = (fu·x_d + cu, fv·y_d + cv) (OpenCV convention: integer
// values at pixel centres), where the distorted (x_d, y_d) are:
//
//   radtan (Kalibr's radial-tangential, OpenCV's k1 k2 p1 p2; k = [k1, k2, p1, p2]):
//     x_d = x·(1 + k1·r² + k2·r⁴) + 2·p1·x·y + p2·(r² + 2x²)
//     y_d = y·(1 + k1·r² + k2·r⁴) + p1·(r² + 2y²) + 2·p2·x·y
//   equidistant (Kalibr's equidistant, OpenCV's fisheye; k = [k1, k2, k3, k4]):
//     θ = atan(r),  θ_d = θ·(1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸)
//     (x_d, y_d) = (θ_d / r)·(x, y)          (→ (x, y) as r → 0)
//
// Intrinsics are the vector [fu, fv, cu, cv] (px), the distortion the four
// coefficients above; both models have four.
#pragma once

#include <ceres/rotation.h>

#include <cmath>
#include <string>

namespace murk::calibration {

enum class DistortionModel { kRadTan, kEquidistant };

/// Kalibr's name: "radtan" or "equidistant".
inline std::string Name(DistortionModel m) { return m == DistortionModel::kRadTan ? "radtan" : "equidistant"; }
/// The sensor.yaml (EuRoC) name: "radial-tangential" or "equidistant".
inline std::string SensorYamlName(DistortionModel m) {
  return m == DistortionModel::kRadTan ? "radial-tangential" : "equidistant";
}

/// (x_d, y_d) of normalised (x, y) under `model` with coefficients d[4].
template <class T>
void Distort(DistortionModel model, const T* d, const T& x, const T& y, T* x_d, T* y_d) {
  using std::atan;
  using std::sqrt;
  const T r2 = x * x + y * y;
  if (model == DistortionModel::kRadTan) {
    const T radial = T(1.0) + d[0] * r2 + d[1] * r2 * r2;
    *x_d = x * radial + T(2.0) * d[2] * x * y + d[3] * (r2 + T(2.0) * x * x);
    *y_d = y * radial + d[2] * (r2 + T(2.0) * y * y) + T(2.0) * d[3] * x * y;
    return;
  }
  // Equidistant: θ_d / r → 1 − r²/3 + … as r → 0; below r² = 1e-16 the
  // scale is 1 to double precision (and its derivative 0).
  T scale(1.0);
  if (r2 > T(1e-16)) {
    const T r = sqrt(r2);
    const T theta = atan(r);
    const T t2 = theta * theta;
    const T theta_d = theta * (T(1.0) + t2 * (d[0] + t2 * (d[1] + t2 * (d[2] + t2 * d[3]))));
    scale = theta_d / r;
  }
  *x_d = scale * x;
  *y_d = scale * y;
}

/// Pixel uv[2] of p_C[3] through intrinsics k[4] = [fu, fv, cu, cv] and
/// distortion d[4]; false (uv untouched) when Z ≤ 0.
template <class T>
bool Project(DistortionModel model, const T* k, const T* d, const T* p_C, T* uv) {
  if (!(p_C[2] > T(0.0))) return false;
  const T x = p_C[0] / p_C[2], y = p_C[1] / p_C[2];
  T x_d, y_d;
  Distort(model, d, x, y, &x_d, &y_d);
  uv[0] = k[0] * x_d + k[2];
  uv[1] = k[1] * y_d + k[3];
  return true;
}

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
