// Statistics that say how alike two sensors are, for `murk fidelity` and
// `murk calibrate imu-noise`: spectra of an IMU signal, its Allan
// deviation, the regularity of sample times, the sharpness of images and
// how long features track in them.  Pure functions of the samples.
#pragma once

#include <cstdint>
#include <vector>

namespace murk::calibration {

/// One-sided power spectral density by Welch's method: segments of
/// `segment` samples with half overlap, each with its mean removed and a
/// Hann window w, averaged:
///   P(f_k) = c_k·|Σ_n w_n·x_n·e^(−2πi·kn/N)|² / (f_s·Σ_n w_n²),
/// c_k = 2 except at 0 and the Nyquist frequency (1).  Units of x² per Hz;
/// Σ_k P(f_k)·Δf is the variance of x (Parseval).
struct Spectrum {
  double df_hz{0.0};
  std::vector<double> psd;  // at f_k = k·df_hz, k = 0 … N/2
};
Spectrum WelchPsd(const std::vector<double>& x, double sample_rate_hz, int segment = 256);

/// rms of the signal in lo ≤ f < hi (the Nyquist bin included when hi
/// reaches it):
/// √(Σ P(f_k)·Δf).
double BandRms(const Spectrum& s, double lo_hz, double hi_hz);

/// Overlapping Allan deviation of a rate signal x sampled every tau0 at
/// averaging times m·tau0, θ the integral of x:
///   σ²(τ) = Σ_k (θ_{k+2m} − 2θ_{k+m} + θ_k)² / (2τ²·(N − 2m)).
std::vector<double> AllanDeviation(const std::vector<double>& x, double tau0_s, const std::vector<int>& m);
/// Cluster sizes m spaced by `ratio` from 1 up to a tenth of n.
std::vector<int> AllanClusterSizes(std::size_t n, double ratio = 1.25);

/// White-noise density N and random walk K from an Allan deviation, the
/// Kalibr / allan_variance_ros way: the line of slope −½ fitted where the
/// curve falls with that slope, read at τ = 1 s (σ = N/√τ), and the line of
/// slope +½ fitted where it rises with that slope, read at τ = 3 s
/// (σ = K·√(τ/3)).  A curve that never rises gives K from its last point
/// as an upper bound (`random_walk_bounded` false).
struct AllanNoise {
  double white_density{0.0};  // N: unit/√Hz (rad/s/√Hz, m/s²/√Hz)
  double random_walk{0.0};    // K: unit·√Hz (rad/s²/√Hz, m/s³/√Hz)
  bool random_walk_bounded{true};
};
AllanNoise FitAllanNoise(const std::vector<double>& tau_s, const std::vector<double>& adev);

/// Sample intervals of a stream of stamps.
struct IntervalStats {
  int samples{0};
  double median_s{0.0}, mean_s{0.0}, std_s{0.0}, min_s{0.0}, max_s{0.0};
  double jitter_p99_s{0.0};     // 99th percentile of |Δt − median|
  double gaps_share{0.0};       // share of intervals above 1.5 × the median
  double out_of_order_share{0.0};  // share of intervals ≤ 0
};
IntervalStats SampleIntervals(const std::vector<std::int64_t>& t_ns);

/// Sharpness of a mono image (any depth, as floats scaled to 0–1):
/// gradient energy mean(|∇I|²) with central differences, and the variance
/// of the 4-neighbour Laplacian.
struct Sharpness {
  double gradient_energy{0.0};
  double laplacian_variance{0.0};
};
Sharpness ImageSharpness(const float* image, int width, int height);  // row-major


}  // namespace murk::calibration
