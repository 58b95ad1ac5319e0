# A murk tune space (docs/scale.md): three of the filter's parameters and one
# of the entropy mask's, tuned on mine_dust on 2026-12-18 (docs/experiments.md).
- {key: estimator.ekf.max_landmarks, type: int, low: 12, high: 40}
- {key: estimator.ekf.mahalanobis_gate, type: float, low: 4.0, high: 30.0, log: true}
- {key: estimator.ekf.bearing_walk, type: float, low: 0.0001, high: 0.01, log: true}
- {key: estimator.entropy_mask.visible.weight_sigma, type: float, low: 0.1, high: 1.0}
