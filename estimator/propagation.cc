#include "estimator/propagation.h"

#include <cmath>

#include "models/geometry.h"
#include "models/messages.h"

namespace murk::estimator {

CameraMotion CameraMotionOf(const FilterState& x, int camera, const Eigen::Vector3d& omega_B) {
  const Eigen::Matrix3d R = x.q_W_B.toRotationMatrix();
  const Eigen::Matrix3d R_C_B = x.cameras[camera].q_B_C.toRotationMatrix().transpose();
  const Eigen::Vector3d& t = x.cameras[camera].p_B_C;
  const Eigen::Vector3d v_B = R.transpose() * x.v_W;
  const Eigen::Vector3d y = v_B + omega_B.cross(t);
  CameraMotion m;
  m.omega_C = R_C_B * omega_B;
  m.v_C = R_C_B * y;
  m.d_omega_C.setZero();
  m.d_v_C.setZero();
  const int k = CameraIndex(camera);
  m.d_v_C.block<3, 3>(0, kV) = R_C_B * R.transpose();
  m.d_v_C.block<3, 3>(0, kTheta) = R_C_B * R.transpose() * Skew(x.v_W);
  m.d_v_C.block<3, 3>(0, kBg) = R_C_B * Skew(t);
  m.d_v_C.block<3, 3>(0, k) = R_C_B * Skew(y);
  m.d_v_C.block<3, 3>(0, k + 3) = R_C_B * Skew(omega_B);
  m.d_omega_C.block<3, 3>(0, kBg) = -R_C_B;
  m.d_omega_C.block<3, 3>(0, k) = R_C_B * Skew(omega_B);
  return m;
}

LandmarkStep PropagateLandmark(const LandmarkState& l, const Eigen::Vector3d& omega_C,
                               const Eigen::Vector3d& v_C, double dt) {
  const Eigen::Vector3d mu = l.bearing();
  const Eigen::Matrix3d dRt = Exp(-omega_C * dt);
  const Eigen::Vector3d xv = mu - l.rho * dt * v_C;
  const Eigen::Vector3d w = dRt * xv;
  const double n = w.norm();
  LandmarkStep s;
  s.next = l;
  SetBearing(s.next, w / n);
  s.next.rho = l.rho / n;
  const Eigen::Vector3d mu1 = s.next.bearing();

  Eigen::Matrix3d d_out_d_w;  // rows δμ'(2), ρ'(1)
  d_out_d_w.topRows<2>() = s.next.Tangent().transpose() * Skew(mu1) / n;
  d_out_d_w.row(2) = -l.rho * w.transpose() / (n * n * n);
  const Eigen::Matrix<double, 3, 2> dw_dmu = -dRt * Skew(mu) * l.Tangent();
  const Eigen::Vector3d dw_drho = -dRt * v_C * dt;
  s.d_landmark.leftCols<2>() = d_out_d_w * dw_dmu;
  s.d_landmark.col(2) = d_out_d_w * dw_drho;
  s.d_landmark(2, 2) += 1.0 / n;
  s.d_v_C = d_out_d_w * (-l.rho * dt * dRt);
  s.d_omega_C = d_out_d_w * (dRt * Skew(xv) * RightJacobian(-omega_C * dt) * dt);
  return s;
}

FilterState Propagate(const FilterState& x, const Eigen::Vector3d& omega_m, const Eigen::Vector3d& f_m,
                      double dt, Transition* t) {
  const Eigen::Vector3d g(0.0, 0.0, -kGravity_m_s2);
  const Eigen::Vector3d a = f_m - x.b_a;
  const Eigen::Vector3d w = omega_m - x.b_g;
  const Eigen::Matrix3d R = x.q_W_B.toRotationMatrix();
  const Eigen::Vector3d acc = R * a + g;
  FilterState y = x;
  y.p_W = x.p_W + x.v_W * dt + 0.5 * acc * dt * dt;
  y.v_W = x.v_W + acc * dt;
  y.q_W_B = (x.q_W_B * ExpQ(w * dt)).normalized();

  std::array<CameraMotion, kCameras> motion;
  // Landmarks move with the camera's mid-interval velocity, v + ½(R·a + g)·dt,
  // as the position does (the start's velocity lags them by dt/2, which a
  // time-offset estimate reads as 2.5 ms at 200 Hz); its error adds
  // ∂v_mid/∂δθ = −½[R·a]×·dt and ∂v_mid/∂δb_a = −½R·dt through v_C.
  FilterState x_mid = x;
  x_mid.v_W = x.v_W + 0.5 * acc * dt;
  for (int c = 0; c < kCameras; ++c) {
    motion[c] = CameraMotionOf(x_mid, c, w);
    const Eigen::Matrix3d R_C_W = x.cameras[c].q_B_C.toRotationMatrix().transpose() * R.transpose();
    motion[c].d_v_C.block<3, 3>(0, kTheta) -= 0.5 * dt * R_C_W * Skew(R * a);
    motion[c].d_v_C.block<3, 3>(0, kBa) -= 0.5 * dt * R_C_W * R;
  }
  if (t) {
    t->dt = dt;
    t->F_robot.setIdentity();
    const Eigen::Matrix3d Ra = Skew(R * a);
    t->F_robot.block<3, 3>(kP, kV) = Eigen::Matrix3d::Identity() * dt;
    t->F_robot.block<3, 3>(kP, kTheta) = -0.5 * Ra * dt * dt;
    t->F_robot.block<3, 3>(kP, kBa) = -0.5 * R * dt * dt;
    t->F_robot.block<3, 3>(kV, kTheta) = -Ra * dt;
    t->F_robot.block<3, 3>(kV, kBa) = -R * dt;
    const Eigen::Matrix3d d_theta_bg = -y.q_W_B.toRotationMatrix() * RightJacobian(w * dt) * dt;
    t->F_robot.block<3, 3>(kTheta, kBg) = d_theta_bg;
    t->G_theta_gyro = d_theta_bg;
    t->G_v_accel = -R * dt;
    t->G_p_accel = -0.5 * R * dt * dt;
    t->F_landmark_robot.assign(x.landmarks.size(), Matrix3xRobot::Zero());
    t->F_landmark.assign(x.landmarks.size(), Eigen::Matrix3d::Identity());
  }
  for (std::size_t i = 0; i < x.landmarks.size(); ++i) {
    const LandmarkState& l = x.landmarks[i];
    if (!l.active) continue;
    const CameraMotion& m = motion[l.camera];
    const LandmarkStep s = PropagateLandmark(l, m.omega_C, m.v_C, dt);
    y.landmarks[i] = s.next;
    if (t) {
      t->F_landmark[i] = s.d_landmark;
      t->F_landmark_robot[i] = s.d_omega_C * m.d_omega_C + s.d_v_C * m.d_v_C;
    }
  }
  return y;
}

void PropagateCovariance(Eigen::MatrixXd& P, const FilterState& x, const Transition& t,
                         const ProcessNoise& noise, const std::array<bool, kCameras>& extrinsics_online,
                         Eigen::MatrixXd* workspace) {
  const int D = static_cast<int>(P.rows());
  const int R = kLandmarkStart;
  std::vector<int> active;
  for (std::size_t i = 0; i < x.landmarks.size(); ++i)
    if (x.landmarks[i].active) active.push_back(static_cast<int>(i));

  // A = F·P (rows), then P' = A·Fᵀ (columns), using P' = P'ᵀ: the robot
  // columns are formed for every row, a landmark's columns from its own row
  // block down, and the rest mirrored.  A is then needed only left of and on
  // its block diagonal: robot rows on the robot columns, landmark row block
  // k on columns [0, k + 3).  F_robot's rows below δθ are identity rows
  // (biases, extrinsics), copied; a free slot's rows of A and columns of P'
  // are zero.
  constexpr int kMoving = kBa;  // δp, δv, δθ
  Eigen::MatrixXd local;
  Eigen::MatrixXd& A = workspace ? *workspace : local;
  A.resize(D, D);
  A.block(kMoving, 0, R - kMoving, R) = P.block(kMoving, 0, R - kMoving, R);
  A.topLeftCorner(kMoving, R).noalias() = t.F_robot.topRows<kMoving>() * P.topLeftCorner(R, R);
  for (std::size_t i = 0; i < x.landmarks.size(); ++i)
    if (!x.landmarks[i].active) A.middleRows<3>(LandmarkIndex(static_cast<int>(i))).setZero();
  for (int i : active) {
    const int k = LandmarkIndex(i), n = k + 3;
    // F_landmark_robot is non-zero on δv, δθ, δb_a (adjacent), δb_g and the
    // owner camera's δφ, δt only.
    const Matrix3xRobot& G = t.F_landmark_robot[i];
    const int c = CameraIndex(x.landmarks[static_cast<std::size_t>(i)].camera);
    auto A_k = A.block<3, Eigen::Dynamic>(k, 0, 3, n);
    A_k.noalias() = G.middleCols<9>(kV) * P.block<9, Eigen::Dynamic>(kV, 0, 9, n);
    A_k.noalias() += G.middleCols<3>(kBg) * P.block<3, Eigen::Dynamic>(kBg, 0, 3, n);
    A_k.noalias() += G.middleCols<6>(c) * P.block<6, Eigen::Dynamic>(c, 0, 6, n);
    A_k.noalias() += t.F_landmark[i] * P.block<3, Eigen::Dynamic>(k, 0, 3, n);
  }
  P.middleCols(kMoving, R - kMoving) = A.middleCols(kMoving, R - kMoving);
  P.leftCols(kMoving).noalias() = A.leftCols(R) * t.F_robot.topRows<kMoving>().transpose();
  for (std::size_t i = 0; i < x.landmarks.size(); ++i)
    if (!x.landmarks[i].active) P.middleCols<3>(LandmarkIndex(static_cast<int>(i))).setZero();
  for (int i : active) {  // ascending: the rows above k are final when mirrored
    const int k = LandmarkIndex(i), m = D - k;
    const Matrix3xRobot& G = t.F_landmark_robot[i];
    const int c = CameraIndex(x.landmarks[static_cast<std::size_t>(i)].camera);
    auto P_k = P.block<Eigen::Dynamic, 3>(k, k, m, 3);
    P_k.noalias() = A.block<Eigen::Dynamic, 9>(k, kV, m, 9) * G.middleCols<9>(kV).transpose();
    P_k.noalias() += A.block<Eigen::Dynamic, 3>(k, kBg, m, 3) * G.middleCols<3>(kBg).transpose();
    P_k.noalias() += A.block<Eigen::Dynamic, 6>(k, c, m, 6) * G.middleCols<6>(c).transpose();
    P_k.noalias() += A.block<Eigen::Dynamic, 3>(k, k, m, 3) * t.F_landmark[i].transpose();
    P.block<Eigen::Dynamic, 3>(0, k, k, 3) = P.block<3, Eigen::Dynamic>(k, 0, 3, k).transpose();
  }

  // Q: white noise of the step (densities σ² over dt) and random walks.
  const double dt = t.dt;
  const ImuNoiseParams& imu = noise.imu;
  const double qg = imu.gyro_noise_density_rad_s_rthz * imu.gyro_noise_density_rad_s_rthz / dt;
  const double qa = imu.accel_noise_density_m_s2_rthz * imu.accel_noise_density_m_s2_rthz / dt;
  // Gyro noise moves the attitude and every landmark (G_l = ∂l'/∂δb_g),
  // accelerometer noise the position, the velocity and every landmark
  // (G_l = ∂l'/∂δb_a).  The (a, b) block and its mirror get one product, so
  // P stays symmetric.
  auto add_white = [&](double q, const std::vector<int>& rows, const std::vector<Eigen::Matrix3d>& G) {
    for (std::size_t a = 0; a < rows.size(); ++a) {
      const Eigen::Matrix3d qG_a = q * G[a];
      P.block<3, 3>(rows[a], rows[a]).noalias() += qG_a * G[a].transpose();
      for (std::size_t b = a + 1; b < rows.size(); ++b) {
        const Eigen::Matrix3d Q_ab = qG_a * G[b].transpose();
        P.block<3, 3>(rows[a], rows[b]) += Q_ab;
        P.block<3, 3>(rows[b], rows[a]) += Q_ab.transpose();
      }
    }
  };
  std::vector<int> rows_g = {kTheta}, rows_a = {kP, kV};
  std::vector<Eigen::Matrix3d> G_g = {t.G_theta_gyro}, G_a = {t.G_p_accel, t.G_v_accel};
  for (int i : active) {
    rows_g.push_back(LandmarkIndex(i));
    rows_a.push_back(LandmarkIndex(i));
    G_g.push_back(t.F_landmark_robot[i].block<3, 3>(0, kBg));
    G_a.push_back(t.F_landmark_robot[i].block<3, 3>(0, kBa));
  }
  add_white(qg, rows_g, G_g);
  add_white(qa, rows_a, G_a);
  const double wa = imu.accel_random_walk_m_s3_rthz, wg = imu.gyro_random_walk_rad_s2_rthz;
  P.block<3, 3>(kBa, kBa).diagonal().array() += wa * wa * dt;
  P.block<3, 3>(kBg, kBg).diagonal().array() += wg * wg * dt;
  for (int c = 0; c < kCameras; ++c) {
    if (!extrinsics_online[c]) continue;
    const int k = CameraIndex(c);
    P.block<3, 3>(k, k).diagonal().array() +=
        noise.extrinsic_rotation_rad_rts * noise.extrinsic_rotation_rad_rts * dt;
    P.block<3, 3>(k + 3, k + 3).diagonal().array() +=
        noise.extrinsic_translation_m_rts * noise.extrinsic_translation_m_rts * dt;
  }
  for (int c = 0; c < kCameras; ++c)
    P(TimeOffsetIndex(c), TimeOffsetIndex(c)) += noise.time_offset_s_rts[c] * noise.time_offset_s_rts[c] * dt;
  for (int i : active) {
    const int k = LandmarkIndex(i);
    P(k, k) += noise.bearing_rad_rts * noise.bearing_rad_rts * dt;
    P(k + 1, k + 1) += noise.bearing_rad_rts * noise.bearing_rad_rts * dt;
    P(k + 2, k + 2) += noise.inverse_depth_rts * noise.inverse_depth_rts * dt;
  }
}

}  // namespace murk::estimator
