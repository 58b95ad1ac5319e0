// The covariance operations of estimator/state_helper.h against closed forms.
#include "estimator/state_helper.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

namespace murk::estimator {
namespace {

// A random positive-definite covariance over a state with `landmarks` slots.
Eigen::MatrixXd RandomCovariance(int landmarks, unsigned seed) {
  std::srand(seed);
  const int n = kLandmarkStart + kLandmarkDim * landmarks;
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n);
  return 1e-4 * (A * A.transpose() + Eigen::MatrixXd::Identity(n, n));
}

// A landmark read off an image whose time offset is uncertain: its bearing
// error is δμ = a·δt_d + n.  The covariance is that of the linear map
// (x, n) ↦ (x with the landmark's block = (a·δt_d + n, n_ρ)), i.e.
// J·blkdiag(P_x, σ_μ²·I, σ_ρ²)·Jᵀ; the rest of P is untouched.
TEST(InsertLandmarkCovariance, IsTheCovarianceOfTheBearingThroughTheTimeOffset) {
  const int slot = 1, td = TimeOffsetIndex(0), k = LandmarkIndex(slot);
  Eigen::MatrixXd P = RandomCovariance(3, 7);
  const Eigen::MatrixXd before = P;
  const Eigen::Vector2d a(-250.0, 40.0);  // rad per s: a pixel velocity of ~250 px/s at f = 1
  const double s_mu = 0.002, s_rho = 0.5;
  InsertLandmarkCovariance(slot, s_mu, s_rho, td, a, P);

  const int n = static_cast<int>(P.rows());
  Eigen::MatrixXd Px = before;  // the old landmark forgotten: its block is replaced by (n_μ, n_ρ)
  Px.middleRows<kLandmarkDim>(k).setZero();
  Px.middleCols<kLandmarkDim>(k).setZero();
  Px.block<3, 3>(k, k) = Eigen::Vector3d(s_mu * s_mu, s_mu * s_mu, s_rho * s_rho).asDiagonal();
  Eigen::MatrixXd J = Eigen::MatrixXd::Identity(n, n);
  J.block<2, 1>(k, td) = a;  // δμ = n_μ + a·δt_d
  const Eigen::MatrixXd expected = J * Px * J.transpose();
  EXPECT_LT((P - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(P(k, td), a.x() * before(td, td), 1e-15);
  EXPECT_EQ(P(k + 2, td), 0.0);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff(), 0.0);

  // a = 0: the landmark is uncorrelated, diag(σ_μ², σ_μ², σ_ρ²).
  Eigen::MatrixXd Q = before;
  InsertLandmarkCovariance(slot, s_mu, s_rho, td, Eigen::Vector2d::Zero(), Q);
  EXPECT_EQ(Q.middleRows<3>(k).leftCols(k).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(Q(k, k), s_mu * s_mu);
  EXPECT_EQ(Q(k + 2, k + 2), s_rho * s_rho);
}

}  // namespace
}  // namespace murk::estimator
