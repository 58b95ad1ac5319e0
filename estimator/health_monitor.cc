#include "estimator/health_monitor.h"

#include <cmath>

#include "models/messages.h"

namespace murk::estimator {

void HealthMonitor::Restart(std::int64_t t_ns) {
  last_established_ns_ = t_ns;
  inserted_since_established_ = 0;
}

std::string HealthMonitor::Check(std::int64_t t_ns, const FilterState& x, const Eigen::MatrixXd& P, int established,
                                 int inserted) {
  inserted_since_established_ += inserted;
  std::string why;
  const double pos_sigma = std::sqrt(P.block<3, 3>(kP, kP).diagonal().maxCoeff());
  if (!AllFinite(x) || !P.allFinite())
    why = "non-finite state or covariance";
  else if (x.v_W.norm() > params_.max_speed_m_s)
    why = "speed " + std::to_string(x.v_W.norm()) + " m/s";
  else if (pos_sigma > params_.max_position_sigma_m)
    why = "position sigma " + std::to_string(pos_sigma) + " m";
  // Enough established landmarks, or too few inserted to tell: not lost.
  const bool enough = established >= params_.min_established_landmarks;
  if (enough) inserted_since_established_ = 0;
  if (enough || inserted_since_established_ < params_.min_established_landmarks) last_established_ns_ = t_ns;
  if (why.empty() && ToSeconds(t_ns - last_established_ns_) > params_.max_unestablished_s)
    why = "fewer than " + std::to_string(params_.min_established_landmarks) + " established landmarks for " +
          std::to_string(ToSeconds(t_ns - last_established_ns_)) + " s";
  if (!why.empty()) Restart(t_ns);
  return why;
}

}  // namespace murk::estimator
