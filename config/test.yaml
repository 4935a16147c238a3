# Tiny config for CI and quick checks: seconds.
puddle:
  n: [10, 20]
  transitions: {eta: 1.0e-7, renormalise: true, reward_points_per_axis: 4}
  value_iteration: {theta: 1.0e-6, max_sweeps: 10000, order: ascending,
                    checkpoint_every_sweeps: null, checkpoint_every_seconds: 60}
  evaluation: {starts_per_axis: 100, seed: 7, max_steps: 500}
  figures:
    bitstring_n: 10
    trajectory_n: 20
    trajectory_starts: {A: [0.05, 0.55], B: [0.35, 0.15], C: [0.3, 0.95]}
    fig4_8: {n: 40}              # Eq. 4.1's limit at N = 40^2, as the thesis draws it
    figA_1: {n: 10, cell: [2, 8], successor: [5, 10]}   # App. A.2's share (Fig. A.1)
  vq:
    maps: [10, 20]
    blockings: [[0, 1]]
    distortions: [state_value, difference_count, control_input]
    n_codewords: [1, 2, 3, 4, 8]
    pilot: {stride: 4, max_capped_share: 0.01}
    lloyd_max_iterations: 20
    checkpoint_every_seconds: 60
    vqvi:                          # value iteration for VQ maps, Sec. 4.1.2 (Fig. 4.4, 4.5)
      maps: [10, 20]
      max_sweeps: 50
      theta: 1.0e-6
      fig4_7: {n: 20, n_codewords: 3}
    blocking_study:                # Sec. 4.2: made on demand (snakemake results/puddle/fig4_11.png)
      in_all: false                # whether the default target makes them too
      fig4_10: {maps: [10, 20]}   # horizontal against vertical blocking
      fig4_11:                     # every (w_x, w_y) of one map against its entropy
        n: 10
        minus_J_steps: [20.52, 21.0]     # the thesis's targets (its uncompressed map: 20.51)
        above_uncompressed: [0.01, 0.49] # the same margins over our uncompressed map's -J
    value_loss:                    # Sec. 4.1.1: value lost when actions change (Fig. 4.1-4.3)
      fig4_1: {n: 20, change: {x: 0.705, y: 0.905, action: left}}   # a right action turned left
      fig4_2: {n: 10}                # every single change tried, the most serious drawn
      fig4_3: {n: 10}                # every facing pair of neighbours tried
    layered:                       # multi-layered VQ, Sec. 4.3 (Fig. 4.15, Tables 4.2, 4.3)
      n_layers: 2                  # the double layered (DLVQ) map
      table4_3:                    # N_c of the next finer map tuned against each of these maps
        maps: [10]
        n_codewords: [1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64, 96, 128]
    figures:
      fig3_10: {n: 20, n_codewords: 4, blockings: [[10, 10], [0, 1]]}
      fig7_2: {n: 20, n_codewords: 4}
      fig3_19: {n: 20}              # VQ maps better than the 20^2 map
      fig3_13: {uncompressed: [10, 20], cells_per_axis: 20}
  baselines:                       # Sec. 2.4, 3.6.2 and the peers
    in_all: false
    value_functions:
      samples: [2, 10]
      bits: [8, 16]
      plain: [10, 20]
      interpolation: [10, 20]
      tile: [10]
      starts_per_axis: 20
      fig2_15: [10]
      fig2_17: [10, 20]
    trees:
      maps: [10, 20]
      max_nodes: 300
      fig3_16: {n: 20, n_nodes: [30, 200]}
    peers:
      maps: [10, 20]
      max_leaf_nodes: 100
      compressors: [zlib, lzma, zstd]
    targets_minus_J_steps: [20.5, 21.0, 22.0]
acrobot:                         # a coarse-velocity grid: the whole chain in seconds
  in_all: false
  maps:
    normal: {n_theta1: 36, n_theta2: 36, n_dtheta1: 24, n_dtheta2: 54}
    coarse_b: {n_theta1: 18, n_theta2: 18, n_dtheta1: 24, n_dtheta2: 54, final_rule: centre}
  substeps: 1
  theta: 1.0e-5
  max_sweeps: 5000
  max_time_s: 60
  vq:
    map: normal
    n_codewords: [1, 2, 4, 8, 16, 32, 64, 128]
    lloyd_max_iterations: 20
  mapsearch: {maps: [coarse_b], losses: [1.0]}   # on demand: snakemake mapsearch_acrobot
  figures: {fig5_14: {n_codewords: 1}}
ball:                              # the coarse grid (6,300 states): the whole chain in seconds
  in_all: false
  grid: coarse
  final_rule: union
  off_field: {states: leave, test: corners, zero_distortion: true}   # the ball off the field: NOTES.md
  off_field_readings:              # on demand: snakemake ball_off_field (side by side)
    - {states: leave, test: corners}
    - {states: forbid, test: corners}
    - {states: forbid, test: centre}
    - {states: teleport, test: corners}
  mapsearch: {losses: [1.0]}      # on demand: snakemake mapsearch_ball
  thesis_map: {blocking: w1-1-2-3-5, n_codewords: 8, n_trials: 300}   # Sec. 6.2.6's VQ map
  tables: {robot_samples: 4000, ball_samples: 2000, cutoff: 0.01, seed: 0}
  initial_values: zero
  max_sweeps: 3000
  evaluation: {n_trials: 300, max_steps: 100, seed: 0, start_distribution: cells}
  vq: {n_parts: 3, min_elements: 20, max_elements: 200, ratios: [0.1, 0.02]}
  conditions:
    n_trials: 10
    seed: 0
    noise: {position_mm: 233.0, theta_deg: 6.5, ball_distance_rel: 0.3, ball_phi_deg: 0.0}
goalkeeper:                        # the coarse grid (1,080 states): the chain in seconds
  in_all: false
  grid: coarse
  action_set: distinct
  tables: {robot_samples: 4000, ball_samples: 2000, cutoff: 0.01, seed: 0}
  initial_values: zero
  max_sweeps: 3000
  evaluation: {n_trials: 300, max_steps: 200, seed: 0}
  vq: {n_parts: 3, min_elements: 4, max_elements: 50, n_blockings: 3}
scoring:                           # the coarse grid (72,900 8-D states): the chain in seconds
  in_all: false
  grid: coarse
  tables: {robot_samples: 4000, ball_samples: 2000, cutoff: 0.01, seed: 0, zeta: 100,
           reverse_test: seen_majority}
  initial_values: zero
  max_sweeps: 3000
  evaluation: {n_trials: 300, max_decisions: 180, seed: 0}
  vi8:
    in_tables: true
    store_dir: results/scoring/store
    stop_delta_steps: 0
    max_sweeps: 3000
    restart: false
    scheduler: null
    slabs_per_task: 1
    evaluation_sweeps: 20
  vq8:
    in_scoring: true
    n_codewords: 16
    start: split
    compare_starts: [partition]
    max_iterations: 30
    checkpoint_seconds: 5
    store_dir: results/scoring/store
    restart: false
gym:                               # seconds: coarse grids, few episodes (the issue's runs: config.yaml)
  in_all: false
  envs:
    MountainCar-v0:
      params: {counts: [40, 40], samples_per_axis: 3}
      value_iteration: {theta: 1.0e-6, max_sweeps: 5000}
      vq:
        blockings: [[1, 0]]
        n_codewords: [1, 2, 4]
        lloyd_max_iterations: 10
        vqvi: {method: monotone, max_sweeps: 5}
      evaluation: {episodes: 10, seed: 0}
    CartPole-v1:
      params: {counts: [4, 4, 8, 8], samples_per_axis: 1}
      value_iteration: {theta: 1.0e-6, max_sweeps: 5000}
      vq:
        blockings: [[1, 1, 1, 0]]
        n_codewords: [1, 2, 4]
        lloyd_max_iterations: 10
        vqvi: {method: monotone, max_sweeps: 5}
      evaluation: {episodes: 10, seed: 0}
tasks:
  in_all: false
  defs:
    brake:
      module: examples/user_task/brake.py
      params: {n_x: 12, n_v: 12, samples_per_axis: 2}
      value_iteration: {theta: 1.0e-6, max_sweeps: 5000}
      vq:
        blockings: [[1, 0]]
        n_codewords: [1, 2, 4]
        lloyd_max_iterations: 10
        vqvi: {method: monotone, max_sweeps: 5}
      evaluation: {episodes: 20, seed: 0}
localisation:                      # tiny: seconds
  in_all: false                    # snakemake --cores 2 localisation (needs the ball task's map and chosen VQ map)
  landmarks:                       # the 2003 field (Sec. 6.1.2): corner and halfway-line poles 100 mm outside the side walls, and the goals
    poles: [[-2100, 1450], [0, 1450], [2100, 1450], [-2100, -1450], [0, -1450], [2100, -1450]]
    goals: [[2100, 0], [-2100, 0]]
    pole_width_mm: 103.0
    goal_width_mm: 600.0
  camera:                          # ERS-210 (Sec. 6.1.1); phi_sigma_deg and frames_per_step calibrated to Sec. 6.1.3's 233 mm, 6.5 deg
    fov_deg: 57.6
    width_px: 176
    min_range_mm: 300.0
    max_range_mm: 5000.0
    phi_sigma_deg: 18.0
    h_sigma_px: 1.0
    pan_deg: [-60.0, 0.0, 60.0]
    frames_per_step: 1
  sensor_model: {n_measurements: 3000, seed: 0, eps_max_deg: 45.5}   # Eq. B.9's tables (App. B.2.4: 71,920 measurements)
  filter: {n_particles: 100, alpha_th: 0.001, motion_rel: 0.1, motion_xy_mm: 10.0, motion_theta_deg: 1.0, resample_ess: 0.5}
  variants: [uniform, plain, sensor, expansion, blend]
  errors: {n_poses: 2, n_steps: 20, burn_in: 5, seed: 0, true_motion: [0.1, 5.0, 1.0]}
  kidnap: {n_runs: 1, n_steps: 20, kidnap_step: 8, seed: 0}
  protocol:                        # Table 6.9 (Sec. 6.2.6) in the protocol mode, with the strict mode beside
    n_trials: [5, 10]
    seed: 0
    max_steps: 100
    position_mm: 233.0             # Gaussian pose errors of Sec. 6.1.3
    theta_deg: 6.5
    ball_phi_deg: 0.0
    contact_ahead_mm: 150.0
    contact_half_width_mm: 115.0
    ball_visible_phi_deg: 118.0
    true_motion: [0.0, 0.0, 0.0]
    burn_in: 5
    vq_map: chosen                 # or {blocking: w1-1-3-9-15, n_codewords: 8}: the thesis's map (Sec. 6.2.6)
    readings:
      - {mode: strict, pose: gaussian, ball_error: gaussian, ball_rel: 0.3}
      - {mode: protocol, pose: gaussian, persistence: 0.0, ball_error: gaussian, ball_rel: 0.3}
      - {mode: protocol, pose: gaussian, persistence: 0.0, ball_error: uniform, ball_rel: 0.3}
      - {mode: protocol, pose: gaussian, persistence: 0.9, ball_error: gaussian, ball_rel: 0.3}
      - {mode: protocol, pose: gaussian, persistence: 0.9, ball_error: uniform, ball_rel: 0.3}
      - {mode: protocol, pose: mcl, variant: uniform, ball_error: gaussian, ball_rel: 0.3}
      - {mode: protocol, pose: mcl, variant: uniform, ball_error: uniform, ball_rel: 0.3}
