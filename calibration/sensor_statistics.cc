#include "calibration/sensor_statistics.h"


#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>

#include "models/quantile.h"

namespace murk::calibration {

Spectrum WelchPsd(const std::vector<double>& x, double sample_rate_hz, int segment) {
  Spectrum s;
  const std::size_t n = static_cast<std::size_t>(segment);
  s.df_hz = sample_rate_hz / segment;
  s.psd.assign(n / 2 + 1, 0.0);
  if (x.size() < n) return s;
  std::vector<double> w(n);
  double w2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    w[i] = 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(i) / static_cast<double>(n));  // periodic Hann
    w2 += w[i] * w[i];
  }
  // Twiddles e^(−2πi·j/N) once.
  std::vector<std::complex<double>> twiddle(n);
  for (std::size_t j = 0; j < n; ++j) twiddle[j] = std::polar(1.0, -2.0 * M_PI * static_cast<double>(j) / static_cast<double>(n));
  int segments = 0;
  std::vector<double> y(n);
  for (std::size_t start = 0; start + n <= x.size(); start += n / 2, ++segments) {
    const double mean = std::accumulate(x.begin() + start, x.begin() + start + n, 0.0) / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) y[i] = (x[start + i] - mean) * w[i];
    for (std::size_t k = 0; k <= n / 2; ++k) {
      std::complex<double> sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) sum += y[i] * twiddle[(k * i) % n];
      const double c = (k == 0 || k == n / 2) ? 1.0 : 2.0;
      s.psd[k] += c * std::norm(sum) / (sample_rate_hz * w2);
    }
  }
  for (double& p : s.psd) p /= segments;
  return s;
}

double BandRms(const Spectrum& s, double lo_hz, double hi_hz) {
  double sum = 0.0;
  const double nyquist = s.df_hz * static_cast<double>(s.psd.size() - 1);
  for (std::size_t k = 0; k < s.psd.size(); ++k) {
    const double f = s.df_hz * static_cast<double>(k);
    // A band that reaches the Nyquist frequency (within half a bin: a
    // measured rate is not exactly the nominal one) includes its bin.
    const bool to_nyquist = hi_hz >= nyquist - 0.5 * s.df_hz;
    if (f >= lo_hz && (f < hi_hz || (to_nyquist && k + 1 == s.psd.size()))) sum += s.psd[k] * s.df_hz;
  }
  return std::sqrt(sum);
}

std::vector<int> AllanClusterSizes(std::size_t n, double ratio) {
  std::vector<int> m;
  for (double v = 1.0; v <= static_cast<double>(n) / 10.0; v *= ratio) {
    const int k = static_cast<int>(std::lround(v));
    if (m.empty() || k > m.back()) m.push_back(k);
  }
  return m;
}

std::vector<double> AllanDeviation(const std::vector<double>& x, double tau0_s, const std::vector<int>& ms) {
  std::vector<double> theta(x.size() + 1, 0.0);
  for (std::size_t k = 0; k < x.size(); ++k) theta[k + 1] = theta[k] + x[k] * tau0_s;
  const std::size_t n = theta.size();
  std::vector<double> adev;
  for (int m : ms) {
    const std::size_t mm = static_cast<std::size_t>(m);
    if (2 * mm >= n) {
      adev.push_back(std::nan(""));
      continue;
    }
    double sum = 0.0;
    for (std::size_t k = 0; k + 2 * mm < n; ++k) {
      const double d = theta[k + 2 * mm] - 2.0 * theta[k + mm] + theta[k];
      sum += d * d;
    }
    const double tau = m * tau0_s;
    adev.push_back(std::sqrt(sum / (2.0 * tau * tau * static_cast<double>(n - 2 * mm))));
  }
  return adev;
}

AllanNoise FitAllanNoise(const std::vector<double>& tau_s, const std::vector<double>& adev) {
  AllanNoise out;
  const std::size_t n = std::min(tau_s.size(), adev.size());
  if (n < 3) return out;
  // Local log-log slopes between neighbours.
  auto slope = [&](std::size_t i) {
    return (std::log(adev[i + 1]) - std::log(adev[i])) / (std::log(tau_s[i + 1]) - std::log(tau_s[i]));
  };
  // White noise: mean of log(σ·√τ) where the slope is within 0.15 of −½
  // (at short τ, where the white noise rules); else at the smallest τ.
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (std::abs(slope(i) + 0.5) < 0.15) {
      sum += 0.5 * (std::log(adev[i] * std::sqrt(tau_s[i])) + std::log(adev[i + 1] * std::sqrt(tau_s[i + 1])));
      ++count;
    }
  }
  out.white_density = count > 0 ? std::exp(sum / count) : adev[0] * std::sqrt(tau_s[0]);
  // Random walk: mean of log(σ·√(3/τ)) where the slope is within 0.15 of +½.
  sum = 0.0;
  count = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    if (std::abs(slope(i) - 0.5) < 0.15) {
      sum += 0.5 * (std::log(adev[i] * std::sqrt(3.0 / tau_s[i])) + std::log(adev[i + 1] * std::sqrt(3.0 / tau_s[i + 1])));
      ++count;
    }
  }
  if (count > 0) {
    out.random_walk = std::exp(sum / count);
  } else {
    out.random_walk = adev[n - 1] * std::sqrt(3.0 / tau_s[n - 1]);
    out.random_walk_bounded = false;
  }
  return out;
}

IntervalStats SampleIntervals(const std::vector<std::int64_t>& t_ns) {
  IntervalStats s;
  s.samples = static_cast<int>(t_ns.size());
  if (t_ns.size() < 2) return s;
  std::vector<double> dt;
  for (std::size_t i = 1; i < t_ns.size(); ++i) dt.push_back(static_cast<double>(t_ns[i] - t_ns[i - 1]) * 1e-9);
  s.median_s = Quantile(dt, 0.5);
  s.mean_s = std::accumulate(dt.begin(), dt.end(), 0.0) / static_cast<double>(dt.size());
  double var = 0.0;
  std::vector<double> dev;
  int gaps = 0, back = 0;
  for (double d : dt) {
    var += (d - s.mean_s) * (d - s.mean_s);
    dev.push_back(std::abs(d - s.median_s));
    gaps += d > 1.5 * s.median_s;
    back += d <= 0.0;
  }
  s.std_s = std::sqrt(var / static_cast<double>(dt.size()));
  s.min_s = *std::min_element(dt.begin(), dt.end());
  s.max_s = *std::max_element(dt.begin(), dt.end());
  s.jitter_p99_s = Quantile(dev, 0.99);
  s.gaps_share = static_cast<double>(gaps) / static_cast<double>(dt.size());
  s.out_of_order_share = static_cast<double>(back) / static_cast<double>(dt.size());
  return s;
}

Sharpness ImageSharpness(const float* im, int w, int h) {
  Sharpness s;
  if (w < 3 || h < 3) return s;
  double g2 = 0.0, l1 = 0.0, l2 = 0.0;
  const double count = static_cast<double>(w - 2) * (h - 2);
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      const float* p = &im[static_cast<std::size_t>(y) * w + x];
      const double gx = 0.5 * (p[1] - p[-1]), gy = 0.5 * (p[w] - p[-w]);
      const double lap = p[1] + p[-1] + p[w] + p[-w] - 4.0 * p[0];
      g2 += gx * gx + gy * gy;
      l1 += lap;
      l2 += lap * lap;
    }
  }
  s.gradient_energy = g2 / count;
  s.laplacian_variance = l2 / count - (l1 / count) * (l1 / count);
  return s;
}

}  // namespace murk::calibration
