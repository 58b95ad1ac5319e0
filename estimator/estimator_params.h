// `estimator:` in a scenario, a replay's --set and the ROS node's
// parameters: everything the filter is configured with, in one struct, so
// every source runs the same filter (docs/configuration.md lists the keys).
#pragma once

#include "estimator/ekf_params.h"
#include "estimator/entropy_mask.h"
#include "estimator/feature_candidates.h"
#include "models/params.h"

namespace murk::estimator {

/// The paper's landmark selection and the filter.
struct EstimatorParams {
  EntropyMaskConfig entropy_mask;
  CornerParams corners;
  EkfParams ekf;
  // In closed loop the controller sees the filter's output this late: its
  // processing latency, in sim time (at least one physics step).  The
  // default rounds up the p99 of the filter's CPU time per frame on
  // mine_dust (3.8 ms, docs/performance.md).
  double latency_s{0.005};

  template <class V>
  void Visit(V& v) {
    v("latency_s", latency_s, InRange(0.0, 1.0));
    v("entropy_mask", entropy_mask);
    v("corners", corners);
    v("ekf", ekf);
  }
};

}  // namespace murk::estimator
