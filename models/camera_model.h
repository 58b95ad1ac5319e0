// Pinhole camera with one of Kalibr's two distortion models: the one camera
// model the simulator renders with, the estimator projects with and the
// calibrator (calibration/) estimates.
//
// Camera frame C: x right, y down, z forward (optical axis).  Pixel (u, v):
// u to the right, v down, integer values at pixel centres (OpenCV).  A point
// p_C = (X, Y, Z), Z > 0, has normalised coordinates x_n = (x, y) =
// (X/Z, Y/Z), r² = x² + y², and pixel (u, v) = (fx·x_d + cx, fy·y_d + cy),
// where the distorted x_d = (x_d, y_d) is:
//   radtan (Kalibr's radial-tangential, OpenCV's k1 k2 p1 p2):
//     x_d = x·(1 + k1·r² + k2·r⁴) + 2·p1·x·y + p2·(r² + 2x²)
//     y_d = y·(1 + k1·r² + k2·r⁴) + p1·(r² + 2y²) + 2·p2·x·y
//   equidistant (Kalibr's equidistant, OpenCV's fisheye; k1 k2 k3 k4):
//     θ = atan(r),  θ_d = θ·(1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸)
//     x_d = (θ_d / r)·x_n                      (→ x_n as r → 0)
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <utility>

#include "models/params.h"

namespace murk {

enum class DistortionModel { kRadTan, kEquidistant };

template <>
struct EnumNames<DistortionModel> {
  static constexpr std::pair<DistortionModel, const char*> kNames[] = {{DistortionModel::kRadTan, "radtan"},
                                                                       {DistortionModel::kEquidistant, "equidistant"}};
};

/// θ_d(θ) = θ·(1 + k1·θ² + k2·θ⁴ + k3·θ⁶ + k4·θ⁸), equidistant's d = (k1..k4).
template <class T>
T EquidistantTheta(const T& theta, const T* d) {
  const T t2 = theta * theta;
  return theta * (T(1.0) + t2 * (d[0] + t2 * (d[1] + t2 * (d[2] + t2 * d[3]))));
}

/// x_d of normalised (x, y) under `model` with its four coefficients d
/// (radtan: k1, k2, p1, p2; equidistant: k1..k4), the equations above.  A
/// template on the scalar: the calibrator's Ceres problem differentiates it
/// (ceres::Jet), CameraModel calls it with double.
template <class T>
void DistortPoint(DistortionModel model, const T* d, const T& x, const T& y, T* x_d, T* y_d) {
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
    scale = EquidistantTheta(atan(r), d) / r;
  }
  *x_d = scale * x;
  *y_d = scale * y;
}

/// Pixel uv[2] of p_C[3] through k[4] = [fx, fy, cx, cy] and distortion
/// d[4]; false (uv untouched) when Z ≤ 0.  No image bounds (CameraModel
/// checks them).
template <class T>
bool ProjectPoint(DistortionModel model, const T* k, const T* d, const T* p_C, T* uv) {
  if (!(p_C[2] > T(0.0))) return false;
  const T x = p_C[0] / p_C[2], y = p_C[1] / p_C[2];
  T x_d, y_d;
  DistortPoint(model, d, x, y, &x_d, &y_d);
  uv[0] = k[0] * x_d + k[2];
  uv[1] = k[1] * y_d + k[3];
  return true;
}

struct CameraIntrinsics {
  int width{644};
  int height{482};
  double fx{460.0}, fy{460.0};  // px
  double cx{321.5}, cy{240.5};  // px
  double k1{0.0}, k2{0.0}, p1{0.0}, p2{0.0};  // radtan: k1, k2, p1, p2; equidistant: k1, k2 (and k3, k4)
  DistortionModel distortion{DistortionModel::kRadTan};
  double k3{0.0}, k4{0.0};  // equidistant only

  /// The model's four coefficients: radtan (k1, k2, p1, p2), equidistant
  /// (k1, k2, k3, k4).
  std::array<double, 4> Coefficients() const {
    return distortion == DistortionModel::kRadTan ? std::array<double, 4>{k1, k2, p1, p2}
                                                  : std::array<double, 4>{k1, k2, k3, k4};
  }
  /// Sets them, the other model's two left as they are.
  void SetCoefficients(const std::array<double, 4>& d) {
    k1 = d[0];
    k2 = d[1];
    if (distortion == DistortionModel::kRadTan) {
      p1 = d[2];
      p2 = d[3];
    } else {
      k3 = d[2];
      k4 = d[3];
    }
  }

  template <class V>
  void Visit(V& v) {
    v("width", width, InRange(16, 8192));
    v("height", height, InRange(16, 8192));
    v("fx", fx, Positive());
    v("fy", fy, Positive());
    v("cx", cx);
    v("cy", cy);
    v("k1", k1, InRange(-1.0, 1.0));
    v("k2", k2, InRange(-1.0, 1.0));
    v("p1", p1, InRange(-0.1, 0.1));
    v("p2", p2, InRange(-0.1, 0.1));
    v("distortion", distortion);
    v("k3", k3, InRange(-1.0, 1.0));
    v("k4", k4, InRange(-1.0, 1.0));
  }
};

class CameraModel {
 public:
  /// ConfigError ("intrinsics: …") when an equidistant camera has p1 or p2,
  /// or a radtan camera k3 or k4: coefficients the model does not have.
  explicit CameraModel(const CameraIntrinsics& k);

  /// Distorts normalized coordinates x_n (DistortPoint); optional Jacobian
  /// ∂x_d/∂x_n:
  ///   radtan: by hand from the equations above;
  ///   equidistant: x_d = s(r)·x_n with s = θ_d/r, so
  ///     ∂x_d/∂x_n = s·I + (s'(r)/r)·x_n·x_nᵀ,
  ///     s'(r) = (θ_d'(θ)·r/(1 + r²) − θ_d)/r²,
  ///     θ_d'(θ) = 1 + 3k1·θ² + 5k2·θ⁴ + 7k3·θ⁶ + 9k4·θ⁸.
  Eigen::Vector2d Distort(const Eigen::Vector2d& x_n, Eigen::Matrix2d* d_xd_d_xn = nullptr) const;
  /// Inverts Distort (to 1e-12 within the image): radtan by Gauss–Newton;
  /// equidistant by Newton on θ_d(θ) = |x_d|, then x_n = x_d·tan θ/|x_d|.
  Eigen::Vector2d Undistort(const Eigen::Vector2d& x_d) const;

  /// Pixel of the point p_C (needs Z > 0; returns false otherwise or if the
  /// pixel is outside the image); optional Jacobian ∂(u,v)/∂p_C.
  bool Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* d_uv_d_p = nullptr) const;
  /// Unit bearing vector in C of the ray through pixel uv.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& uv) const;

  bool InImage(const Eigen::Vector2d& uv, double margin_px = 0.0) const;
  const CameraIntrinsics& intrinsics() const { return k_; }

 private:
  CameraIntrinsics k_;
  std::array<double, 4> d_;  // k_.Coefficients()
};

}  // namespace murk
