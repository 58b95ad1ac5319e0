#include "estimator/state_helper.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "models/messages.h"

namespace murk::estimator {

void ResetCovariance(const EkfParams& params, Eigen::MatrixXd& P) {
  P.setZero();
  auto diag = [&](int k, double s) { P.block<3, 3>(k, k).diagonal().setConstant(s * s); };
  diag(kV, params.initial_velocity_sigma);
  P(kTheta, kTheta) = P(kTheta + 1, kTheta + 1) = params.initial_tilt_sigma * params.initial_tilt_sigma;
  P(kTheta + 2, kTheta + 2) = params.initial_yaw_sigma * params.initial_yaw_sigma;
  diag(kBa, params.initial_accel_bias_sigma);
  diag(kBg, params.initial_gyro_bias_sigma);
  for (int c = 0; c < kCameras; ++c) {
    if (!CameraParamsOf(params, c).estimate_extrinsics) continue;
    diag(CameraIndex(c), params.extrinsic_rotation_sigma);
    diag(CameraIndex(c) + 3, params.extrinsic_translation_sigma);
  }
  for (int c = 0; c < kCameras; ++c)
    if (CameraParamsOf(params, c).estimate_time_offset)
      P(TimeOffsetIndex(c), TimeOffsetIndex(c)) = params.time_offset_sigma_s * params.time_offset_sigma_s;
}

void SetStaticTiltAndBiasCovariance(const EkfParams& params, const ImuNoiseParams& imu,
                                    const Eigen::Quaterniond& q_W_B, Eigen::MatrixXd& P) {
  const double g = kGravity_m_s2;
  const double sb = params.initial_accel_bias_sigma;
  const double sn = imu.accel_noise_density_m_s2_rthz / std::sqrt(params.init_duration_s);
  const Eigen::Matrix3d P_beta = Eigen::Vector3d(sb * sb, sb * sb, sn * sn).asDiagonal();
  Eigen::Matrix3d P_theta = Eigen::Vector3d(sb * sb + sn * sn, sb * sb + sn * sn, 0.0).asDiagonal();
  P_theta /= g * g;
  P_theta(2, 2) = params.initial_yaw_sigma * params.initial_yaw_sigma;
  Eigen::Matrix3d P_theta_beta = Eigen::Matrix3d::Zero();
  P_theta_beta(0, 1) = -sb * sb / g;
  P_theta_beta(1, 0) = sb * sb / g;
  const Eigen::Matrix3d R = q_W_B.toRotationMatrix();
  P.block<3, 3>(kTheta, kTheta) = P_theta;
  P.block<3, 3>(kBa, kBa) = R.transpose() * P_beta * R;
  P.block<3, 3>(kTheta, kBa) = P_theta_beta * R;
  P.block<3, 3>(kBa, kTheta) = (P_theta_beta * R).transpose();
}

void InsertLandmarkCovariance(int slot, double bearing_sigma_rad, double inverse_depth_sigma, int time_offset_index,
                              const Eigen::Vector2d& d_mu_d_td, Eigen::MatrixXd& P) {
  RemoveLandmarkCovariance(slot, P);
  const int k = LandmarkIndex(slot);
  const Eigen::RowVectorXd td_row = P.row(time_offset_index);  // zero at the landmark's own columns
  P.middleRows<2>(k) = d_mu_d_td * td_row;
  P.middleCols<2>(k) = P.middleRows<2>(k).transpose();
  P.block<2, 2>(k, k) = d_mu_d_td * d_mu_d_td.transpose() * P(time_offset_index, time_offset_index) +
                        bearing_sigma_rad * bearing_sigma_rad * Eigen::Matrix2d::Identity();
  P(k + 2, k + 2) = inverse_depth_sigma * inverse_depth_sigma;
}

void RemoveLandmarkCovariance(int slot, Eigen::MatrixXd& P) {
  const int k = LandmarkIndex(slot);
  P.middleRows<kLandmarkDim>(k).setZero();
  P.middleCols<kLandmarkDim>(k).setZero();
}

void PropagateMeanAndCovariance(FilterState& x, Eigen::MatrixXd& P, const Eigen::Vector3d& omega_m,
                                const Eigen::Vector3d& f_m, double dt, const ProcessNoise& noise,
                                const std::array<bool, kCameras>& extrinsics_online, Transition* transition,
                                Eigen::MatrixXd* workspace) {
  FilterState next = Propagate(x, omega_m, f_m, dt, transition);
  // F is taken at the state before the step (its landmarks and owners).
  PropagateCovariance(P, x, *transition, noise, extrinsics_online, workspace);
  x = std::move(next);
}

void EkfUpdate(FilterState& x, Eigen::MatrixXd& P, const Eigen::Matrix<double, Eigen::Dynamic, 2>& P_Ht,
               const Eigen::Matrix2d& S, const Eigen::Vector2d& r) {
  const Eigen::MatrixXd K = P_Ht * S.inverse();
  x = BoxPlus(x, K * r);
  P.noalias() -= K * S * K.transpose();
  Symmetrize(P);
}

void EkfUpdate(FilterState& x, Eigen::MatrixXd& P, const Eigen::MatrixXd& P_Ht, const Eigen::MatrixXd& S,
               const Eigen::VectorXd& r) {
  const Eigen::LDLT<Eigen::MatrixXd> S_ldlt(S);
  const Eigen::MatrixXd K = S_ldlt.solve(P_Ht.transpose()).transpose();
  x = BoxPlus(x, K * r);
  P.noalias() -= K * P_Ht.transpose();
  Symmetrize(P);
}

void InflatePosition(double sigma_m, Eigen::MatrixXd& P) {
  P.block<3, 3>(kP, kP).diagonal().setConstant(sigma_m * sigma_m);
}

void InflateForReinitialization(const EkfParams& params, Eigen::MatrixXd& P) {
  auto inflate = [&](int k, double sigma) {
    const double var = std::max(P(k, k), sigma * sigma);
    P.row(k).setZero();
    P.col(k).setZero();
    P(k, k) = var;
  };
  for (int i = 0; i < 3; ++i) {
    inflate(kP + i, params.reinit_position_sigma_m);
    inflate(kV + i, params.reinit_velocity_sigma_m_s);
  }
  inflate(kTheta + 2, params.reinit_yaw_sigma_rad);
}

// Each pair of mirrored entries gets the same sum (a + b = b + a).
void Symmetrize(Eigen::MatrixXd& P) {
  const Eigen::Index n = P.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) P(i, j) = P(j, i) = 0.5 * (P(i, j) + P(j, i));
    P(j, j) = 0.5 * (P(j, j) + P(j, j));
  }
}

}  // namespace murk::estimator
