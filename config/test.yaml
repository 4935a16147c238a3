# Tiny config for CI and quick checks: seconds.
puddle:
  n: [10, 20]
  transitions: {eta: 1.0e-7, renormalise: true, reward_points_per_axis: 4}
  value_iteration: {theta: 1.0e-6, max_sweeps: 10000, order: ascending}
  evaluation: {starts_per_axis: 100, seed: 7, max_steps: 500}
  figures:
    bitstring_n: 10
    trajectory_n: 20
    trajectory_starts: {A: [0.05, 0.55], B: [0.35, 0.15], C: [0.3, 0.95]}
