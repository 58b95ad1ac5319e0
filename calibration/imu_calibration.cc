#include "calibration/imu_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "models/geometry.h"
#include "models/params.h"

namespace murk::calibration {
namespace {

// The gyro's samples as times [s after t0_ns] and rates.
struct Gyro {
  std::int64_t t0_ns{0};
  std::vector<double> tau;
  std::vector<Eigen::Vector3d> omega;

  Gyro(const std::vector<ImuSample>& imu, std::int64_t t0) : t0_ns(t0) {
    for (const ImuSample& s : imu) {
      tau.push_back(1e-9 * static_cast<double>(s.t_ns - t0_ns));
      omega.push_back(s.omega_B);
    }
  }
  double Seconds(std::int64_t t_ns) const { return 1e-9 * static_cast<double>(t_ns - t0_ns); }
  // The segment [tau[i], tau[i+1]] holding t (clamped to the ends).
  std::size_t Segment(double t) const {
    const auto it = std::upper_bound(tau.begin(), tau.end(), t);
    const std::size_t i = it == tau.begin() ? 0 : static_cast<std::size_t>(it - tau.begin()) - 1;
    return std::min(i, tau.size() - 2);
  }
  Eigen::Vector3d At(double t) const {
    const std::size_t i = Segment(t);
    const double alpha = (t - tau[i]) / (tau[i + 1] - tau[i]);
    return omega[i] + alpha * (omega[i + 1] - omega[i]);
  }
};

inline double ValueOf(double x) { return x; }
template <class J, int N>
double ValueOf(const ceres::Jet<J, N>& x) {
  return x.a;
}

// ΔR_B(a, b) as a quaternion q[4] (w, x, y, z): the file comment's product.
template <class T>
void Integrate(const Gyro& g, const T& a, const T& b, const T* bias, T* q) {
  q[0] = T(1.0);
  q[1] = q[2] = q[3] = T(0.0);
  std::size_t i = g.Segment(ValueOf(a));
  T u = a;
  for (;;) {
    const bool last = !(g.tau[i + 1] < ValueOf(b)) || i + 2 >= g.tau.size();
    const T v = last ? b : T(g.tau[i + 1]);
    const T m = 0.5 * (u + v);
    const T alpha = (m - g.tau[i]) / (g.tau[i + 1] - g.tau[i]);
    T phi[3];
    for (int k = 0; k < 3; ++k)
      phi[k] = (g.omega[i][k] + alpha * (g.omega[i + 1][k] - g.omega[i][k]) - bias[k]) * (v - u);
    T dq[4], out[4];
    ceres::AngleAxisToQuaternion(phi, dq);
    ceres::QuaternionProduct(q, dq, out);
    for (int k = 0; k < 4; ++k) q[k] = out[k];
    if (last) return;
    u = v;
    ++i;
  }
}

// r(k, l) of the file comment.
struct PairCost {
  const Gyro* gyro;
  double s_k, s_l;      // the frames' stamps [s after t0]
  double q_meas_inv[4];  // ΔR_C(k, l)⁻¹, measured

  template <class T>
  bool operator()(const T* aa_B_C, const T* t_d, const T* bias, T* r) const {
    T dq[4];
    Integrate(*gyro, T(s_k) - t_d[0], T(s_l) - t_d[0], bias, dq);
    T q_BC[4];
    ceres::AngleAxisToQuaternion(aa_B_C, q_BC);
    const T q_CB[4] = {q_BC[0], -q_BC[1], -q_BC[2], -q_BC[3]};
    T tmp[4], predicted[4], e[4];
    ceres::QuaternionProduct(q_CB, dq, tmp);
    ceres::QuaternionProduct(tmp, q_BC, predicted);
    const T qm[4] = {T(q_meas_inv[0]), T(q_meas_inv[1]), T(q_meas_inv[2]), T(q_meas_inv[3])};
    ceres::QuaternionProduct(qm, predicted, e);
    ceres::QuaternionToAngleAxis(e, r);
    return true;
  }
};

double Pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mx += x[i], my += y[i];
  mx /= n, my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

struct Pair {
  std::size_t k, l;
};

// The camera's rate between consecutive frames k and k + 1, at the
// midpoint of their stamps [s after the gyro's t0].
struct CameraRate {
  double mid_s;
  Eigen::Vector3d omega_C;
  std::size_t k;
};

// The frames whose stamps, shifted by any offset in the search range, the gyro covers.
std::vector<CameraOrientation> FramesInsideGyro(const std::vector<CameraOrientation>& camera, const Gyro& gyro,
                                                const ImuCalibrationParams& params) {
  const double margin = params.max_offset_s + 1e-3;
  std::vector<CameraOrientation> frames;
  for (const CameraOrientation& c : camera) {
    const double s = gyro.Seconds(c.s_ns);
    if (s - margin >= gyro.tau.front() && s + margin <= gyro.tau.back()) frames.push_back(c);
  }
  return frames;
}

// Step 1, the rates: ω_C = Log(R_T_C(k)ᵀ·R_T_C(k+1)) / Δt, for frames at
// most max_gap_s apart; at least 10.
std::vector<CameraRate> CameraRates(const std::vector<CameraOrientation>& frames, const Gyro& gyro,
                                    const ImuCalibrationParams& params, const std::string& what) {
  std::vector<CameraRate> rates;
  for (std::size_t k = 0; k + 1 < frames.size(); ++k) {
    const double dt = 1e-9 * static_cast<double>(frames[k + 1].s_ns - frames[k].s_ns);
    if (dt > params.max_gap_s) continue;
    const Eigen::Quaterniond dq = frames[k].q_T_C.conjugate() * frames[k + 1].q_T_C;
    rates.push_back({0.5 * (gyro.Seconds(frames[k].s_ns) + gyro.Seconds(frames[k + 1].s_ns)), LogQ(dq) / dt, k});
  }
  if (rates.size() < 10)
    throw ConfigError(what + ": " + std::to_string(rates.size()) +
                      " pairs of consecutive frames with the target inside the IMU's recording, at least 10 needed");
  return rates;
}

// Step 1, the offset: the t_d (1 ms grid, then a parabola through the best
// three) of the largest correlation between |ω_C| and |ω_B(t − t_d)|; into
// out.correlation_offset_s and out.correlation (at least 0.5).
void CorrelationOffset(const std::vector<CameraRate>& rates, const Gyro& gyro, const ImuCalibrationParams& params,
                       const std::string& what, ImuCalibration& out) {
  std::vector<double> camera_norm;
  for (const CameraRate& r : rates) camera_norm.push_back(r.omega_C.norm());
  auto correlation_at = [&](double t_d) {
    std::vector<double> gyro_norm;
    for (const CameraRate& r : rates) gyro_norm.push_back(gyro.At(r.mid_s - t_d).norm());
    return Pearson(camera_norm, gyro_norm);
  };
  constexpr double kStep = 1e-3;
  const int steps = static_cast<int>(std::round(params.max_offset_s / kStep));
  int best = -steps;
  double best_rho = -2.0;
  for (int i = -steps; i <= steps; ++i) {
    const double rho = correlation_at(i * kStep);
    if (rho > best_rho) best_rho = rho, best = i;
  }
  out.correlation_offset_s = best * kStep;
  if (best > -steps && best < steps) {
    const double y0 = correlation_at((best - 1) * kStep), y2 = correlation_at((best + 1) * kStep);
    const double denominator = y0 - 2 * best_rho + y2;
    if (denominator < 0) out.correlation_offset_s += kStep * 0.5 * (y0 - y2) / denominator;
  }
  out.correlation = correlation_at(out.correlation_offset_s);
  if (out.correlation < 0.5) {
    char b[200];
    std::snprintf(b, sizeof b,
                  ": the camera's and the gyro's rates do not match (correlation %.2f at best, at %+.1f ms; at least "
                  "0.5 needed): is this the camera's IMU, and does the camera see the target while it turns?",
                  out.correlation, 1e3 * out.correlation_offset_s);
    throw ConfigError(what + b);
  }
}

// Step 2: Kabsch.  H = Σ ω_C·ω_Bᵀ = U·S·Vᵀ, R_B_C = V·diag(1, 1, d)·Uᵀ.
// Refused when the gyro's RMS rate about its weakest axis is below 0.05 rad/s.
Eigen::Matrix3d KabschRotation(const std::vector<CameraRate>& rates, const Gyro& gyro, double t_d,
                               const std::string& what) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero(), spread = Eigen::Matrix3d::Zero();
  for (const CameraRate& r : rates) {
    const Eigen::Vector3d w_B = gyro.At(r.mid_s - t_d);
    H += r.omega_C * w_B.transpose();
    spread += w_B * w_B.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> axes(spread / static_cast<double>(rates.size()));
  const double weakest = std::sqrt(std::max(0.0, axes.eigenvalues()(0)));
  if (weakest < 0.05) {
    const Eigen::Vector3d a = axes.eigenvectors().col(0);
    char b[240];
    std::snprintf(b, sizeof b,
                  ": too little rotation about one axis (RMS rate %.3f rad/s about [%.2f %.2f %.2f] of the IMU, at least "
                  "0.05 needed): turn the rig about all three axes",
                  weakest, a.x(), a.y(), a.z());
    throw ConfigError(what + b);
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double d = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixV() * Eigen::Vector3d(1.0, 1.0, d).asDiagonal() * svd.matrixU().transpose();
}

// Step 3: the pairs (k, k + span) of frames close enough in time, and the
// Ceres problem over R_B_C (angle-axis), t_d and the gyro bias on them.
class RotationOffsetProblem {
 public:
  RotationOffsetProblem(const std::vector<CameraOrientation>& frames, const Gyro& gyro,
                        const ImuCalibrationParams& params, const Eigen::Matrix3d& R_B_C, double t_d)
      : frames_(frames), gyro_(gyro), params_(params), t_d_(t_d) {
    for (const int span : params.spans)
      for (std::size_t k = 0; k + static_cast<std::size_t>(span) < frames.size(); ++k) {
        const std::size_t l = k + static_cast<std::size_t>(span);
        if (1e-9 * static_cast<double>(frames[l].s_ns - frames[k].s_ns) <= params.max_gap_s * span)
          pairs_.push_back({k, l});
      }
    const Eigen::AngleAxisd start(R_B_C);
    for (int i = 0; i < 3; ++i) aa_[i] = start.angle() * start.axis()(i);
  }

  /// Two passes (the second without the pairs beyond outlier_factor × RMS)
  /// and the 1σ of the solution, into `out`.
  void Solve(const std::string& what, ImuCalibration& out) {
    std::vector<bool> inlier(pairs_.size(), true);
    for (int pass = 0; pass < 2; ++pass) {
      ceres::Problem problem;
      for (std::size_t i = 0; i < pairs_.size(); ++i)
        if (inlier[i])
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PairCost, 3, 3, 1, 3>(new PairCost(CostOf(pairs_[i]))),
                                   new ceres::HuberLoss(params_.huber_rad), aa_, &t_d_, bias_);
      problem.SetParameterLowerBound(&t_d_, 0, -params_.max_offset_s);
      problem.SetParameterUpperBound(&t_d_, 0, params_.max_offset_s);
      ceres::Solver::Options options;
      options.linear_solver_type = ceres::DENSE_QR;
      options.max_num_iterations = params_.max_iterations;
      ceres::Solver::Summary summary;
      ceres::Solve(options, &problem, &summary);
      out.iterations += static_cast<int>(summary.iterations.size());
      out.converged = summary.termination_type == ceres::CONVERGENCE;
      double sum = 0.0;
      int n = 0;
      std::vector<double> norms(pairs_.size());
      for (std::size_t i = 0; i < pairs_.size(); ++i) {
        norms[i] = ResidualOf(pairs_[i]);
        if (inlier[i]) sum += norms[i] * norms[i], ++n;
      }
      out.rms_rad = std::sqrt(sum / std::max(n, 1));
      out.pairs_used = n;
      if (pass == 1) {
        Sigmas(problem, sum / std::max(1, 3 * n - 7), what, out);
        break;
      }
      for (std::size_t i = 0; i < pairs_.size(); ++i)
        if (norms[i] > params_.outlier_factor * out.rms_rad) inlier[i] = false;
    }
    out.pairs_dropped = static_cast<int>(std::count(inlier.begin(), inlier.end(), false));
    const Eigen::Vector3d aa_v(aa_[0], aa_[1], aa_[2]);
    out.R_B_C = aa_v.norm() > 0 ? Eigen::AngleAxisd(aa_v.norm(), aa_v.normalized()).toRotationMatrix()
                                : Eigen::Matrix3d::Identity();
    out.time_offset_s = t_d_;
    out.gyro_bias = Eigen::Vector3d(bias_[0], bias_[1], bias_[2]);
  }

 private:
  PairCost CostOf(const Pair& p) const {
    const Eigen::Quaterniond m = (frames_[p.k].q_T_C.conjugate() * frames_[p.l].q_T_C).conjugate();
    return PairCost{&gyro_, gyro_.Seconds(frames_[p.k].s_ns), gyro_.Seconds(frames_[p.l].s_ns),
                    {m.w(), m.x(), m.y(), m.z()}};
  }
  double ResidualOf(const Pair& p) const {
    double r[3];
    CostOf(p)(aa_, &t_d_, bias_, r);
    return Eigen::Vector3d(r[0], r[1], r[2]).norm();
  }
  // The covariance scaled by the residual variance s2: the rotation's 1σ
  // about B's axes (δθ = J_l(aa)·δaa, J_l(φ) = J_r(φ)ᵀ), t_d's and the bias's.
  void Sigmas(ceres::Problem& problem, double s2, const std::string& what, ImuCalibration& out) {
    ceres::Covariance::Options co;
    ceres::Covariance covariance(co);
    const std::vector<std::pair<const double*, const double*>> blocks = {{aa_, aa_}, {&t_d_, &t_d_}, {bias_, bias_}};
    if (!covariance.Compute(blocks, &problem))
      throw ConfigError(what + ": the motion does not determine the rotation and time offset (singular covariance)");
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> C_aa, C_b;
    double C_t = 0.0;
    covariance.GetCovarianceBlock(aa_, aa_, C_aa.data());
    covariance.GetCovarianceBlock(&t_d_, &t_d_, &C_t);
    covariance.GetCovarianceBlock(bias_, bias_, C_b.data());
    const Eigen::Matrix3d J = RightJacobian(Eigen::Vector3d(aa_[0], aa_[1], aa_[2])).transpose();
    out.rotation_sigma_rad = (s2 * J * C_aa * J.transpose()).diagonal().cwiseSqrt();
    out.time_offset_sigma_s = std::sqrt(s2 * C_t);
    out.gyro_bias_sigma = (s2 * C_b).diagonal().cwiseSqrt();
  }

  const std::vector<CameraOrientation>& frames_;
  const Gyro& gyro_;
  const ImuCalibrationParams& params_;
  std::vector<Pair> pairs_;
  double aa_[3];
  double t_d_;
  double bias_[3] = {0.0, 0.0, 0.0};
};

}  // namespace

Eigen::Quaterniond IntegrateGyro(const std::vector<ImuSample>& imu, std::int64_t t0_ns, double a, double b,
                                 const Eigen::Vector3d& gyro_bias) {
  const Gyro g(imu, t0_ns);
  double q[4];
  Integrate(g, a, b, gyro_bias.data(), q);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

ImuCalibration CalibrateCameraImu(const std::vector<CameraOrientation>& camera, const std::vector<ImuSample>& imu,
                                  const std::string& what, const ImuCalibrationParams& params) {
  if (imu.size() < 2) throw ConfigError(what + ": fewer than 2 IMU samples");
  const Gyro gyro(imu, imu.front().t_ns);
  const std::vector<CameraOrientation> frames = FramesInsideGyro(camera, gyro, params);
  const std::vector<CameraRate> rates = CameraRates(frames, gyro, params, what);
  ImuCalibration out;
  CorrelationOffset(rates, gyro, params, what, out);
  out.kabsch_R_B_C = KabschRotation(rates, gyro, out.correlation_offset_s, what);
  RotationOffsetProblem(frames, gyro, params, out.kabsch_R_B_C, out.correlation_offset_s).Solve(what, out);
  for (const CameraRate& r : rates)
    out.rates.push_back({frames[r.k].s_ns + (frames[r.k + 1].s_ns - frames[r.k].s_ns) / 2, out.R_B_C * r.omega_C,
                         gyro.At(r.mid_s - out.time_offset_s) - out.gyro_bias});
  return out;
}

}  // namespace murk::calibration
