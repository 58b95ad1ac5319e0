// The filter's divergence checks, after each processed frame:
//   - a non-finite state or covariance;
//   - a speed |v| above `max_speed_m_s`;
//   - a position σ, √max diag(P_pp), above `max_position_sigma_m`;
//   - lost tracks (Bloesch's "many new initialisations"): fewer than
//     `min_established_landmarks` landmarks with `established_updates` good
//     updates for `max_unestablished_s`, while at least that many were
//     inserted — new landmarks no longer survive, the filter is lost even if
//     it is confident.  A camera with nothing to see inserts nothing and is
//     not lost.
// The monitor only tells; the filter decides what a divergence does.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "estimator/ekf_params.h"
#include "estimator/ekf_state.h"

namespace murk::estimator {

class HealthMonitor {
 public:
  explicit HealthMonitor(const EkfParams& params) : params_(params) {}

  /// Restarts the lost-track clock at t (a start, a reset).
  void Restart(std::int64_t t_ns);
  /// The checks at frame time t, with `established` landmarks in the state
  /// and `inserted` of them inserted by this frame.  Returns why the filter
  /// diverged ("" when healthy); a divergence restarts the clock.
  std::string Check(std::int64_t t_ns, const FilterState& x, const Eigen::MatrixXd& P, int established, int inserted);

 private:
  EkfParams params_;
  std::int64_t last_established_ns_{0};  // the last frame with enough established landmarks
  int inserted_since_established_{0};     // landmarks inserted since that frame
};

}  // namespace murk::estimator
