# expect: puddle.vq.figures.fig3_10.n_codewords
# vq fig3 10 codewords beyond vectors: refused before any job runs
puddle:
  n:
  - 10
  - 20
  transitions:
    eta: 1.0e-07
    renormalise: true
    reward_points_per_axis: 4
  value_iteration:
    theta: 1.0e-06
    max_sweeps: 10000
    order: ascending
    checkpoint_every_sweeps: null
    checkpoint_every_seconds: 60
  evaluation:
    starts_per_axis: 100
    seed: 7
    max_steps: 500
  figures:
    bitstring_n: 10
    trajectory_n: 20
    trajectory_starts:
      A:
      - 0.05
      - 0.55
      B:
      - 0.35
      - 0.15
      C:
      - 0.3
      - 0.95
    fig4_8:
      n: 40
  vq:
    maps:
    - 10
    - 20
    blockings:
    - - 0
      - 1
    distortions:
    - state_value
    - difference_count
    - control_input
    n_codewords:
    - 1
    - 2
    - 3
    - 4
    - 8
    lloyd_max_iterations: 20
    checkpoint_every_seconds: 60
    figures:
      fig3_10:
        n: 20
        n_codewords: 8
        blockings:
        - - 10
          - 10
      fig7_2:
        n: 20
        n_codewords: 4
      fig3_13:
        uncompressed:
        - 10
        - 20
        cells_per_axis: 20
