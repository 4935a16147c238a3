# Default experiment: the puddle world of thesis ch. 2-4 at every N of Fig. 2.9-2.13.
# Its measured time: README, Quick start. Other configs live in config/ (config/chapter4.yaml: the rest of ch. 4).
puddle:
  n: [10, 20, 40, 100, 200, 400]      # cells per axis: N = n^2
  transitions:
    eta: 1.0e-7                  # per-axis cut-off of transition probabilities
    renormalise: true
    reward_points_per_axis: 10   # 10 x 10 reticular points per cell (Eq. 2.18)
  value_iteration:
    theta: 1.0e-6
    max_sweeps: 100000
    order: ascending             # the thesis's "for each s", state 0 first
    checkpoint_every_sweeps: null   # progress saved beside the output, by time
    checkpoint_every_seconds: 60
  evaluation:
    starts_per_axis: 1000        # the thesis's 10^6 initial points
    seed: 20040
    max_steps: 1000
  figures:
    bitstring_n: 10
    trajectory_n: 400
    trajectory_starts:           # Fig. 2.11's A, B, C (the thesis gives no coordinates)
      A: [0.05, 0.55]
      B: [0.35, 0.15]
      C: [0.3, 0.95]
    fig4_8: {n: 40}              # Eq. 4.1's limit at N = 40^2, as the thesis draws it
    figA_1: {n: 10, cell: [2, 8], successor: [5, 10]}   # App. A.2's share (Fig. A.1)
  vq:                              # VQ maps, thesis ch. 3 and Sec. 7.2
    maps: [10, 20, 40, 100, 200, 400]
    blockings: [[0, 1]]            # (w_x, w_y); 0 = the whole axis: (sqrt N, 1), Eq. 3.31
    distortions: [state_value, difference_count, control_input]
    other_measures_starts_per_axis: 250   # Fig. 7.1's other two measures from 62,500 starts (full.yaml: 10^6)
    n_codewords: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 16, 32, 64, 128, 256]
    pilot: {stride: 8, max_capped_share: 0.01}   # a map > 1 % capped on every 8th start: -J from those 15,625 (full.yaml: null)
    lloyd_max_iterations: 100
    checkpoint_every_seconds: 60
    vqvi:                          # value iteration for VQ maps, Sec. 4.1.2 (Fig. 4.4, 4.5)
      maps: [10, 20, 40, 100]
      max_sweeps: 100
      theta: 1.0e-6
      fig4_7: {n: 20, n_codewords: 3}
    blocking_study:                # Sec. 4.2: made on demand (snakemake results/puddle/fig4_11.png)
      in_all: false                # whether the default target makes them too
      fig4_10: {maps: [10, 20, 40, 100, 200, 400]}   # horizontal against vertical blocking
      fig4_11:                     # every (w_x, w_y) of one map against its entropy
        n: 40
        minus_J_steps: [20.52, 21.0]     # the thesis's targets (its uncompressed map: 20.51)
        above_uncompressed: [0.01, 0.49] # the same margins over our uncompressed map's -J
    value_loss:                    # Sec. 4.1.1: value lost when actions change (Fig. 4.1-4.3)
      fig4_1: {n: 100, change: {x: 0.705, y: 0.905, action: left}}   # a right action turned left
      fig4_2: {n: 20}                # every single change tried, the most serious drawn
      fig4_3: {n: 20}                # every facing pair of neighbours tried
    layered:                       # multi-layered VQ, Sec. 4.3 (Fig. 4.15, Tables 4.2, 4.3)
      n_layers: 2                  # the double layered (DLVQ) map
      table4_3:                    # N_c of the next finer map tuned against each of these maps
        maps: [10, 20]             # config/chapter4.yaml adds 40, 100, 200
        n_codewords: [1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64, 96, 128]
    figures:
      fig3_10: {n: 100, n_codewords: 10, blockings: [[10, 10], [0, 1]]}
      fig7_2: {n: 100, n_codewords: 4}
      fig3_19: {n: 20}              # VQ maps better than the 20^2 map
      fig3_13: {uncompressed: [20, 40], cells_per_axis: 100}
  baselines:                       # Sec. 2.4, 3.6.2 and the peers: made on demand
    in_all: false                  # snakemake --cores 2 results/puddle/peers.png (about 25 min)
    value_functions:               # agents acting from V by Monte Carlo look-ahead (Fig. 2.15-2.18)
      samples: [10, 100]           # l, next-state samples per action (Eq. 2.19)
      bits: [8, 16]                # z, bits per stored value
      plain: [20, 40, 100, 200, 400]          # sqrt N of the plain tables (Sec. 2.4.4)
      interpolation: [20, 40, 100, 200, 400]  # sqrt N of the interpolated tables
      tile: [10, 20, 40, 100, 200]            # sqrt N_tile (Sec. 2.4.4 lists 20..200; its text also uses 10)
      starts_per_axis: 200         # 4 x 10^4 starts: an agent looks ahead every step (full.yaml: 1000)
      fig2_15: [10, 20, 40]        # N_tile drawn
      fig2_17: [10, 20, 40, 100]   # N drawn
    trees:                         # binary-tree policies (Fig. 3.16-3.18, Table 3.2, Fig. 4.16)
      maps: [10, 20, 40, 100, 200, 400]       # value functions the distortion comes from
      max_nodes: 9000              # N_node = n 10^m up to this, before the cuts
      fig3_16: {n: 400, n_nodes: [300, 2000]} # the thesis's trees (a) and (b)
    peers:                         # what a user would pick instead
      maps: [10, 20, 40, 100, 200, 400]
      max_leaf_nodes: 9000         # CART trees of n 10^m leaves (2 .. this)
      compressors: [zlib, lzma, zstd]
      search: {top_blockings: 8, full_up_to: 20}   # the map search's kinds in the simulator
    targets_minus_J_steps: [20.3, 20.35, 20.4, 20.5, 20.6, 20.8, 21.0, 21.5, 22.0, 25.0]
acrobot:                         # the height task, thesis ch. 5: made on demand
  in_all: false                  # snakemake --cores 2 results/acrobot/table5_6.csv (about 20 min)
  maps:                          # Table 5.3 and the coarse maps of Sec. 5.3.4 (dense ones: config/full.yaml)
    normal: {n_theta1: 36, n_theta2: 36, n_dtheta1: 144, n_dtheta2: 324}
    coarse_a: {n_theta1: 18, n_theta2: 36, n_dtheta1: 144, n_dtheta2: 324}
    coarse_b: {n_theta1: 18, n_theta2: 18, n_dtheta1: 144, n_dtheta2: 324, final_rule: centre}
  substeps: 1                    # RK4 steps per 0.2 s transition (NOTES.md: one)
  theta: 1.0e-5                  # Sec. 5.3.2
  max_sweeps: 10000
  max_time_s: 200                # a trial still running then is unfinished
  vq:                            # Sec. 5.4: (theta1, theta2) slices, PNN then Lloyd
    map: normal
    n_codewords: [1, 2, 4, 8, 16, 32, 64, 128, 256]
    lloyd_max_iterations: 100
  mapsearch: {maps: [coarse_b], losses: [1.0]}   # on demand: snakemake mapsearch_acrobot
  figures:                       # Fig. 5.14 draws the map beside its VQ map of this N_c
    fig5_14: {n_codewords: 1}
ball:                              # going to ball, thesis Sec. 6.2: made on demand
  in_all: false                    # snakemake --cores 2 ball (about 1 h; see results/README.md)
  grid: thesis                     # Table 6.1 (765,450 states); 'coarse' for tests
  final_rule: union                # Eq. 6.5 as printed; 'intersection' is the NOTES.md reading
  off_field: {states: leave, test: corners, zero_distortion: true}   # the ball off the field: NOTES.md
  off_field_readings:              # on demand: snakemake ball_off_field (side by side)
    - {states: leave, test: corners}
    - {states: forbid, test: corners}
    - {states: forbid, test: centre}
    - {states: teleport, test: corners}
  mapsearch: {losses: [1.0]}      # on demand: snakemake mapsearch_ball
  thesis_map: {blocking: w1-1-3-9-15, n_codewords: 8, n_trials: 5000}   # Sec. 6.2.6's VQ map
  tables: {robot_samples: 100000, ball_samples: 10000, cutoff: 0.01, seed: 0}
  initial_values: zero             # Fig. 2.5 from V = 0; 'saturated' starts at 655.35 steps
  max_sweeps: 3000
  evaluation: {n_trials: 5000, max_steps: 100, seed: 0, start_distribution: cells}
  vq:                              # Sec. 6.2.3: 3 partitions along theta, PNN per blocking
    n_parts: 3
    min_elements: 100
    max_elements: 5000
    ratios: [0.1, 0.02]            # Fig. 6.14, Tables 6.6 and 6.7
  conditions:                      # Sec. 6.2.6 in simulation, noisy sensing (Sec. 6.1.3)
    n_trials: 50
    seed: 0
    noise: {position_mm: 233.0, theta_deg: 6.5, ball_distance_rel: 0.3, ball_phi_deg: 0.0}
goalkeeper:                        # RoboCup goalkeeper, thesis App. C: made on demand
  in_all: false                    # snakemake --cores 2 goalkeeper (minutes; see results/README.md)
  grid: thesis                     # Table C.1(a) (2,980,152 states); 'coarse' (1,080) for tests
  action_set: distinct             # the 40 distinct actions; 'with_repeats': 44, Table C.3's a34-a37 again
  tables: {robot_samples: 100000, ball_samples: 10000, cutoff: 0.01, seed: 0}
  initial_values: zero             # Fig. 2.5 from V = 0; 'saturated' starts at 655.35 steps
  max_sweeps: 3000
  evaluation: {n_trials: 5000, max_steps: 200, seed: 0}   # beyond the thesis: rates per final kind
  vq: {n_parts: 3, min_elements: 100, max_elements: 5000, n_blockings: 4}   # PNN on the 4 blockings of least entropy
scoring:                           # two-robot scoring, thesis Sec. 6.3-6.6: made on demand
  in_all: false                    # snakemake --cores 2 scoring (minutes; see results/README.md)
  grid: thesis                     # Table 6.12 (610,829,100 states); 'coarse' (72,900) for tests
  tables: {robot_samples: 100000, ball_samples: 10000, cutoff: 0.01, seed: 0, zeta: 100,
           reverse_test: seen_majority}
  initial_values: zero             # Fig. 2.5 from V = 0; 'saturated' starts at 655.35 steps
  max_sweeps: 3000
  evaluation: {n_trials: 10000, max_decisions: 180, seed: 0}   # Sec. 6.4.8
  vi8:                             # the 8-D map (Sec. 6.4.6): snakemake --cores 2 scoring_8d, days
    in_tables: false               # true: Table 6.14 gets its 8-D row, Tables 6.15-6.16 and Fig. 6.24 are made
    store_dir: results/scoring/store   # where the work store lives (may be outside the work tree)
    stop_delta_steps: 0            # sweep until no value changes; the thesis stopped below 1 step
    max_sweeps: 3000
    restart: false                 # true discards a checkpoint made by other code, tables or settings
    scheduler: null                # null: this process; local:N: a Dask LocalCluster; tcp://host:8786
    slabs_per_task: 1              # slabs per Dask task
    evaluation_sweeps: 20          # after each full sweep, up to 20 sweeps keeping its actions (same fixed point)
  vq8:                             # compressing the 8-D map (Sec. 6.5, 7.2.4): snakemake --cores 2 scoring_compression
    in_scoring: false              # true: the 'scoring' target makes the compression targets too
    n_codewords: 256               # N_c (Eq. 6.23: 8.23 MB; the 10 MB limit allows N_c <= 310)
    start: split                   # Lloyd's start: split (doubling, as the Acrobot's), partition or sample
    compare_starts: [partition]    # further starts drawn beside it in Fig. 6.30
    max_iterations: 60             # Lloyd iterations at most (the thesis ran 40 compositions)
    checkpoint_seconds: 300        # save the accumulators this often inside a pass
    store_dir: results/scoring/store   # where the Lloyd work folders live
    restart: false                 # true discards a Lloyd folder made by other code, map or settings
gym:                               # Gymnasium classic control as tasks (vqmdp.tasks.gym): on demand
  in_all: false                    # snakemake --cores 2 gym  (results/gym/{env}/summary.csv)
  envs:
    MountainCar-v0:                # solved: -110 mean return (Gymnasium's reward_threshold)
      params: {counts: [60, 60], samples_per_axis: 4}      # (position, velocity)
      value_iteration: {theta: 1.0e-6, max_sweeps: 100000}
      vq:
        blockings: [[1, 0], [0, 1], [4, 4]]                 # widths per axis; 0 = whole axis
        n_codewords: [1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48]
        distortion: state_value
        lloyd_max_iterations: 50
        vqvi: {method: monotone, max_sweeps: 20}
        n_layers: 2
      evaluation: {episodes: 1000, seed: 0}
    CartPole-v1:                   # solved: 475; mirrored (every axis negated, push swapped)
      params: {counts: [8, 8, 16, 16], samples_per_axis: 2}  # (x, x_dot, theta, theta_dot)
      value_iteration: {theta: 1.0e-6, max_sweeps: 100000}
      vq:
        blockings: [[1, 1, 1, 0], [1, 1, 0, 0], [1, 0, 1, 0]]
        n_codewords: [1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64]
        distortion: state_value
        lloyd_max_iterations: 50
        vqvi: {method: monotone, max_sweeps: 20}
        n_layers: 2
      evaluation: {episodes: 1000, seed: 0}
    Pendulum-v1:                   # torque discretised to -2, -1, 0, 1, 2 N m; no threshold
      params: {counts: [64, 64], samples_per_axis: 2}        # (theta, theta_dot)
      value_iteration: {theta: 1.0e-6, max_sweeps: 100000}
      vq:
        blockings: [[1, 0]]
        n_codewords: [1, 2, 4, 8, 16, 32]
        distortion: state_value
        lloyd_max_iterations: 50
        vqvi: {method: monotone, max_sweeps: 20}
      evaluation: {episodes: 1000, seed: 0}
# tasks: a user's own tasks (vqmdp.tasks.Task) are named by their own configs, so that this one
# validates and runs outside a source checkout: the worked example is
#   snakemake --cores 2 --configfile examples/user_task/config.yaml
localisation:                      # Monte Carlo localisation (App. B) and Table 6.9 under the thesis's protocol: made on demand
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
  sensor_model: {n_measurements: 71920, seed: 0, eps_max_deg: 45.5}   # Eq. B.9's tables (App. B.2.4: 71,920 measurements)
  filter: {n_particles: 1000, alpha_th: 0.001, motion_rel: 0.1, motion_xy_mm: 10.0, motion_theta_deg: 1.0, resample_ess: 0.5}
  variants: [uniform, plain, sensor, expansion, blend]
  errors: {n_poses: 12, n_steps: 80, burn_in: 30, seed: 0, true_motion: [0.1, 5.0, 1.0]}
  kidnap: {n_runs: 5, n_steps: 300, kidnap_step: 30, seed: 0}
  protocol:                        # Table 6.9 (Sec. 6.2.6) in the protocol mode, with the strict mode beside
    n_trials: [50, 1000]           # the thesis's 50; the 50-trial row is the first 50 of the 1,000
    seed: 0
    max_steps: 100
    position_mm: 233.0             # Gaussian pose errors of Sec. 6.1.3
    theta_deg: 6.5
    ball_phi_deg: 0.0
    contact_ahead_mm: 150.0
    contact_half_width_mm: 115.0
    ball_visible_phi_deg: 118.0
    true_motion: [0.0, 0.0, 0.0]
    burn_in: 20                    # steps the localiser stands at the start before a trial
    vq_map: chosen                 # or {blocking: w1-1-3-9-15, n_codewords: 8}: the thesis's map (Sec. 6.2.6)
    readings:
      - {mode: strict, pose: gaussian, ball_error: gaussian, ball_rel: 0.3}
      - {mode: strict, pose: gaussian, ball_error: gaussian, ball_rel: 0.15}
      - {mode: protocol, pose: gaussian, persistence: 0.0, ball_error: gaussian, ball_rel: 0.3}
      - {mode: protocol, pose: gaussian, persistence: 0.0, ball_error: gaussian, ball_rel: 0.15}
      - {mode: protocol, pose: gaussian, persistence: 0.0, ball_error: uniform, ball_rel: 0.3}
      - {mode: protocol, pose: gaussian, persistence: 0.0, ball_error: uniform, ball_rel: 0.15}
      - {mode: protocol, pose: gaussian, persistence: 0.9, ball_error: gaussian, ball_rel: 0.3}
      - {mode: protocol, pose: gaussian, persistence: 0.9, ball_error: gaussian, ball_rel: 0.15}
      - {mode: protocol, pose: gaussian, persistence: 0.9, ball_error: uniform, ball_rel: 0.3}
      - {mode: protocol, pose: gaussian, persistence: 0.9, ball_error: uniform, ball_rel: 0.15}
      - {mode: protocol, pose: mcl, variant: uniform, ball_error: gaussian, ball_rel: 0.3}
      - {mode: protocol, pose: mcl, variant: uniform, ball_error: uniform, ball_rel: 0.3}
      - {mode: protocol, pose: mcl, variant: uniform, ball_error: gaussian, ball_rel: 0.15}
