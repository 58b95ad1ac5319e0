// What motion does to an image over the time a sensor integrates it: the
// visible camera's motion blur over its exposure and the microbolometer's
// first-order lag, both as the scene's image carried along the optical flow
// of the camera's own motion.
//
// A static scene point at normalised (x, y) = ((u − c_x)/f_x, (v − c_y)/f_y)
// and depth Z moves in the image, under the camera's twist (v, ω) in C
// (z forward), at
//   u̇ = f_x·[(−v_x + x·v_z)/Z + x·y·ω_x − (1 + x²)·ω_y + y·ω_z]
//   v̇ = f_y·[(−v_y + y·v_z)/Z + (1 + y²)·ω_x − x·y·ω_y − x·ω_z]
// (pinhole; the mild distortion changes the flow by under k₁·r², < 8 % at
// the corners, over a blur of a few pixels).  What pixel u saw s seconds
// ago is what is at u + s·u̇ now:  L(t − s, u) = L(t, u + s·u̇).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "models/camera_model.h"

namespace murk::sim {

/// The camera's velocity and angular velocity, both in C.
struct CameraTwist {
  Eigen::Vector3d v_C{Eigen::Vector3d::Zero()};      // m/s
  Eigen::Vector3d omega_C{Eigen::Vector3d::Zero()};  // rad/s
};

/// The optical flow (u̇, v̇) in px/s per pixel (CV_32FC2) for Z depth
/// `depth_m` (CV_32F; 0, negative or non-finite: infinitely far).
cv::Mat OpticalFlow(const cv::Mat& depth_m, const CameraIntrinsics& k, const CameraTwist& twist);

/// The image integrated over an exposure of `exposure_s` centred on its
/// time: I(u) = (1/T)·∫_{−T/2}^{T/2} J(u + s·u̇) ds, by taps spaced
/// at most `tap_spacing_px` along the flow, a power of two of them up to 16
/// (the midpoint rule: half a pixel puts a ramp's slope within 6 % of the
/// integral's; a smear longer than 8 px takes its taps further apart),
/// summed by doubling in 1 + log₂n passes.  A moving edge becomes a ramp
/// f·v·T/Z pixels wide.
cv::Mat ExposureBlur(const cv::Mat& J, const cv::Mat& flow, double exposure_s, double tap_spacing_px = 0.5);

/// A microbolometer: each pixel's output follows the incident radiance
/// with the first-order time constant τ,
///   y(t) = ∫₀^∞ (1/τ)·e^(−s/τ)·L(t − s) ds,
/// stepped from frame to frame (Δt apart) as
///   y(t) = ∫₀^Δt (1/τ)·e^(−s/τ)·L(t, u + s·u̇) ds + e^(−Δt/τ)·y(t − Δt),
/// the recent past carried along the flow (over 4τ, 98 % of the weight, by
/// taps a pixel apart, summed as ExposureBlur's), the older past as it
/// was read.
/// A scene that steps in temperature reads 1 − e^(−t/τ) of the step after
/// t; behind an edge moving at u̇ the old radiance lingers as e^(−d/(u̇·τ))
/// at a distance d.
class Bolometer {
 public:
  explicit Bolometer(double time_constant_s) : tau_s_(time_constant_s) {}
  /// The output at t_s from the radiance `L` now (CV_32F) and its flow; the
  /// first frame (or one of another size) starts from rest: y = L.
  cv::Mat Respond(const cv::Mat& L, const cv::Mat& flow, double t_s);

 private:
  double tau_s_;
  cv::Mat y_;
  double t_s_{0.0};
};

}  // namespace murk::sim
