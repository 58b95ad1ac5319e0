// The one finite-difference check every analytical Jacobian of the filter
// is tested with: central differences of f (error coordinates out, f(0) = 0)
// against J, column by column.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <functional>
#include <string>

namespace murk::estimator::testing {

/// Fails (naming the entry) unless |J_fd − J| ≤ tol·(1 + max|J|) everywhere.
inline void ExpectJacobianMatchesFiniteDifference(const std::string& what,
                                                  const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                                  const Eigen::MatrixXd& J, double eps = 1e-6, double tol = 1e-6) {
  Eigen::MatrixXd fd(J.rows(), J.cols());
  for (int j = 0; j < J.cols(); ++j) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(J.cols());
    d(j) = eps;
    const Eigen::VectorXd plus = f(d);
    d(j) = -eps;
    const Eigen::VectorXd minus = f(d);
    ASSERT_EQ(plus.size(), J.rows()) << what;
    fd.col(j) = (plus - minus) / (2.0 * eps);
  }
  const double scale = 1.0 + J.cwiseAbs().maxCoeff();
  Eigen::Index r = 0, c = 0;
  const double worst = (fd - J).cwiseAbs().maxCoeff(&r, &c);
  EXPECT_LE(worst, tol * scale) << what << ": entry (" << r << ", " << c << ") analytical " << J(r, c)
                                << " finite difference " << fd(r, c);
}

}  // namespace murk::estimator::testing
