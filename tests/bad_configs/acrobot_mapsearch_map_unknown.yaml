# expect: 'acrobot.mapsearch.maps'
# a map the quality-mode target searches is not one of acrobot.maps: refused before any job runs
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
    vqvi:
      maps:
      - 10
      - 20
      max_sweeps: 50
      theta: 1.0e-06
      fig4_7:
        n: 20
        n_codewords: 3
    blocking_study:
      in_all: false
      fig4_10:
        maps:
        - 10
        - 20
      fig4_11:
        n: 10
        minus_J_steps:
        - 20.52
        - 21.0
        above_uncompressed:
        - 0.01
        - 0.49
    value_loss:
      fig4_1:
        n: 20
        change:
          x: 0.705
          y: 0.905
          action: left
      fig4_2:
        n: 10
      fig4_3:
        n: 10
    layered:
      n_layers: 2
      table4_3:
        maps:
        - 10
        n_codewords:
        - 1
        - 2
        - 3
        - 4
        - 5
        - 6
        - 8
        - 10
        - 12
        - 16
        - 20
        - 24
        - 32
        - 40
        - 48
        - 64
        - 96
        - 128
    figures:
      fig3_10:
        n: 20
        n_codewords: 4
        blockings:
        - - 10
          - 10
        - - 0
          - 1
      fig7_2:
        n: 20
        n_codewords: 4
      fig3_13:
        uncompressed:
        - 10
        - 20
        cells_per_axis: 20
  baselines:
    in_all: false
    value_functions:
      samples:
      - 2
      - 10
      bits:
      - 8
      - 16
      plain:
      - 10
      - 20
      interpolation:
      - 10
      - 20
      tile:
      - 10
      starts_per_axis: 20
      fig2_15:
      - 10
      fig2_17:
      - 10
      - 20
    trees:
      maps:
      - 10
      - 20
      max_nodes: 300
      fig3_16:
        n: 20
        n_nodes:
        - 30
        - 200
    peers:
      maps:
      - 10
      - 20
      max_leaf_nodes: 100
      compressors:
      - zlib
      - lzma
      - zstd
    targets_minus_J_steps:
    - 20.5
    - 21.0
    - 22.0
acrobot:
  in_all: false
  maps:
    normal:
      n_theta1: 36
      n_theta2: 36
      n_dtheta1: 24
      n_dtheta2: 54
    coarse_b:
      n_theta1: 18
      n_theta2: 18
      n_dtheta1: 24
      n_dtheta2: 54
      final_rule: centre
  substeps: 1
  theta: 1.0e-05
  max_sweeps: 5000
  max_time_s: 60
  mapsearch: {maps: [coarse_c], losses: [1.0]}
  vq:
    map: normal
    n_codewords:
    - 1
    - 2
    - 4
    - 8
    - 16
    - 32
    - 64
    - 128
    lloyd_max_iterations: 20
  figures:
    fig5_14:
      n_codewords: 1
