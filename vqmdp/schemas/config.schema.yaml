$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the vqmdp workflow (see config.yaml for the defaults).
type: object
additionalProperties: false
required: [puddle]
properties:
  acrobot:
    $ref: "#/$defs/acrobot"
  ball:
    $ref: "#/$defs/ball"
  scoring:
    $ref: "#/$defs/scoring"
  goalkeeper:
    $ref: "#/$defs/goalkeeper"
  gym:
    description: Gymnasium classic-control environments as tasks (vqmdp.tasks.gym), their maps and VQ maps run back in Gymnasium; results/gym/{env}/.
    type: object
    additionalProperties: false
    required: [in_all, envs]
    properties:
      in_all: {type: boolean, description: "Whether the default target makes them (snakemake gym makes them on demand)."}
      envs:
        type: object
        minProperties: 1
        propertyNames: {enum: [MountainCar-v0, CartPole-v1, Acrobot-v1, Pendulum-v1]}
        additionalProperties: {$ref: "#/$defs/task_entry"}
  tasks:
    description: A user's own tasks (vqmdp.tasks.Task from a module's factory) through the whole chain; results/task/{name}/.
    type: object
    additionalProperties: false
    required: [in_all, defs]
    properties:
      in_all: {type: boolean, description: "Whether the default target makes them (snakemake tasks makes them on demand)."}
      defs:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
        additionalProperties:
          allOf:
            - $ref: "#/$defs/task_entry"
            - required: [module]
  localisation:
    $ref: "#/$defs/localisation"
  puddle:
    description: Puddle world, thesis ch. 2, its VQ maps (ch. 3, 4) and baselines.
    type: object
    additionalProperties: false
    required: [n, transitions, value_iteration, evaluation, figures]
    properties:
      in_all: {type: boolean, description: "Whether the default target makes the puddle world's tables and figures (default true; an example config that runs only its own task sets false)."}
      vq:
        $ref: "#/$defs/vq"
      baselines:
        $ref: "#/$defs/baselines"
      n:
        description: Cells per axis (sqrt N) of each map; every n needs cells inside the goal (n >= 10).
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 10, maximum: 2000}
      transitions:
        type: object
        additionalProperties: false
        required: [eta, renormalise, reward_points_per_axis]
        properties:
          eta:
            description: Per-axis cut-off of transition probabilities (Sec. 2.2.2).
            type: number
            exclusiveMinimum: 0
            maximum: 0.01
          renormalise:
            description: Scale the kept probabilities back to 1 after the cut-off.
            type: boolean
          reward_points_per_axis:
            description: Reticular points per cell axis for the reward average (Eq. 2.18).
            type: integer
            minimum: 1
            maximum: 100
      value_iteration:
        type: object
        additionalProperties: false
        required: [theta, max_sweeps, order, checkpoint_every_sweeps, checkpoint_every_seconds]
        properties:
          theta:
            description: Stop when the largest change of a sweep is below this (Fig. 2.5).
            type: number
            exclusiveMinimum: 0
          max_sweeps: {type: integer, minimum: 1}
          checkpoint_every_sweeps:
            description: Save progress beside the output every this many sweeps (null = by time only).
            type: [integer, "null"]
            minimum: 1
          checkpoint_every_seconds:
            description: Save progress beside the output at least this often.
            type: number
            exclusiveMinimum: 0
          order:
            description: Order of states within a sweep.
            enum: [ascending, descending]
      evaluation:
        type: object
        additionalProperties: false
        required: [starts_per_axis, seed, max_steps]
        properties:
          starts_per_axis:
            description: Start points per axis ((n - 0.5)/k, (m - 0.5)/k); the thesis uses 1000.
            type: integer
            minimum: 1
            maximum: 10000
          seed: {type: integer, minimum: 0}
          max_steps:
            description: Step cap of a run; capped runs are counted in the tables.
            type: integer
            minimum: 1
      figures:
        type: object
        additionalProperties: false
        required: [bitstring_n, trajectory_n, trajectory_starts, fig4_8]
        properties:
          bitstring_n:
            description: The n whose raw map is printed (Fig. 2.12); must be one of puddle.n.
            type: integer
          trajectory_n:
            description: The n whose map drives the paths of Fig. 2.11; must be one of puddle.n.
            type: integer
          trajectory_starts:
            description: Named start points (x, y) of Fig. 2.11.
            type: object
            minProperties: 1
            additionalProperties:
              type: array
              items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
              minItems: 2
              maxItems: 2
          figA_1:
            description: App. A.2's probability share drawn (Fig. A.1) for one cell (iy, ix) and a successor (iy, ix) beyond a wall; made by `snakemake thesis_figures`.
            type: object
            additionalProperties: false
            required: [n, cell, successor]
            properties:
              n: {type: integer, minimum: 2, maximum: 2000}
              cell: {type: array, minItems: 2, maxItems: 2, items: {type: integer}}
              successor: {type: array, minItems: 2, maxItems: 2, items: {type: integer}}
          fig4_8:
            description: The compression-ratio limit of Eq. 4.1 (Fig. 4.8), which needs no map.
            type: object
            additionalProperties: false
            required: [n]
            properties:
              n: {type: integer, minimum: 1, maximum: 2000, description: "sqrt N of the map drawn (the thesis: 40)."}
$defs:
  task_entry:
    description: One task of gym.envs or tasks.defs.
    type: object
    additionalProperties: false
    required: [value_iteration, vq, evaluation]
    properties:
      module: {type: string, description: "A .py file (relative to the workflow's folder) or a dotted module whose factory returns a vqmdp.tasks.Task."}
      factory: {type: string, description: "The module's function (or Task object) name; default 'task'."}
      params: {type: object, description: "Keyword arguments of the factory (for gym: counts, edges, samples_per_axis, discount, actions, mirror, max_steps)."}
      value_iteration:
        type: object
        additionalProperties: false
        required: [theta, max_sweeps]
        properties:
          theta: {type: number, exclusiveMinimum: 0}
          max_sweeps: {type: integer, minimum: 1}
      vq:
        type: object
        additionalProperties: false
        required: [blockings, n_codewords, lloyd_max_iterations]
        properties:
          blockings:
            description: Block widths per grid axis (slowest first); 0 = the whole axis.
            type: array
            minItems: 1
            items: {type: array, minItems: 1, items: {type: integer, minimum: 0}}
          n_codewords:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: integer, minimum: 1}
          distortion: {enum: [state_value, difference_count, control_input]}
          lloyd_max_iterations: {type: integer, minimum: 1}
          vqvi:
            description: VQ value iteration after Lloyd (Fig. 4.4 free, Fig. 4.5 monotone); absent = none.
            type: object
            additionalProperties: false
            properties:
              method: {enum: [free, monotone]}
              max_sweeps: {type: integer, minimum: 1}
              theta: {type: number, exclusiveMinimum: 0}
          n_layers: {type: integer, minimum: 1, maximum: 4, description: "Layers of the multi-layered map whose size is reported (2: DLVQ)."}
      evaluation:
        type: object
        additionalProperties: false
        required: [episodes, seed]
        properties:
          episodes: {type: integer, minimum: 2, description: "Seeded episodes per map (seed + k for episode k); the issue's runs: 1000."}
          seed: {type: integer, minimum: 0}
          threshold: {type: [number, "null"], description: "The return a map must reach; default Gymnasium's reward_threshold (gym), none for a user task (then the uncompressed map's own)."}
  acrobot_grid:
    description: Intervals per axis (theta1, theta2 over 360 deg; velocities over their domain, Table 5.3).
    type: object
    additionalProperties: false
    required: [n_theta1, n_theta2, n_dtheta1, n_dtheta2]
    properties:
      n_theta1: {type: integer, minimum: 2, maximum: 720, multipleOf: 2, description: "Even: the mirror symmetry stores theta1 < 180 deg."}
      n_theta2: {type: integer, minimum: 1, maximum: 720}
      n_dtheta1: {type: integer, minimum: 1, maximum: 2880}
      n_dtheta2: {type: integer, minimum: 1, maximum: 6480}
      final_rule: {enum: [whole, centre], description: "Final cell: y2 >= h on the whole cell, or at its median angles."}
  mapsearch_losses:
    description: "Quality-mode targets of the on-demand map search (vqmdp compress --max-loss L with the search's default candidate grid): -J at most L above the plain map's, on the model and in the task's simulator."
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: number, minimum: 0}
  acrobot:
    description: Acrobot height task, thesis ch. 5.
    type: object
    additionalProperties: false
    required: [in_all, maps, substeps, theta, max_sweeps, max_time_s, vq, figures]
    properties:
      in_all:
        description: Whether the default target builds the Acrobot tables and figures.
        type: boolean
      maps:
        description: The maps of Sec. 5.3.4 by name (Table 5.4 rows); 'minimum' (Eq. 5.8) is always added.
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[a-z][a-z0-9_]*$", not: {const: minimum}}
        additionalProperties: {$ref: "#/$defs/acrobot_grid"}
      substeps:
        description: RK4 steps per 0.2 s transition (the thesis reads as 1).
        type: integer
        minimum: 1
        maximum: 100
      theta: {type: number, exclusiveMinimum: 0, description: "Value iteration stops below this change (thesis 1e-5)."}
      max_sweeps: {type: integer, minimum: 1}
      max_time_s: {type: number, exclusiveMinimum: 0, description: "A trial still running at this time is unfinished."}
      vq:
        type: object
        additionalProperties: false
        required: [map, n_codewords, lloyd_max_iterations]
        properties:
          map: {type: string, description: "The map compressed (one of acrobot.maps)."}
          n_codewords:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: integer, minimum: 1}
          lloyd_max_iterations: {type: integer, minimum: 1}
      mapsearch:
        description: "On demand (snakemake mapsearch_acrobot): every map kind searched on these maps for each loss [s of -J], the chosen map run from Sec. 5.3.4's starts."
        type: object
        additionalProperties: false
        required: [maps, losses]
        properties:
          maps:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: string, description: "One of acrobot.maps."}
          losses: {$ref: "#/$defs/mapsearch_losses"}
      figures:
        type: object
        additionalProperties: false
        required: [fig5_14]
        properties:
          fig5_14:
            description: The torque and y2 records of the map and of one of its VQ maps.
            type: object
            additionalProperties: false
            required: [n_codewords]
            properties:
              n_codewords: {type: integer, minimum: 1, description: "N_c of the VQ map drawn (one of acrobot.vq.n_codewords; the thesis: 1)."}
  sizes:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: integer, minimum: 1, maximum: 2000}
  baselines:
    description: Value-function agents, tile coding, interpolation (Sec. 2.4), binary trees (Sec. 3.6.2) and peers; needs puddle.vq with vqvi and layered.
    type: object
    additionalProperties: false
    required: [in_all, value_functions, trees, peers, targets_minus_J_steps]
    properties:
      in_all:
        description: Whether the default target builds every baseline figure.
        type: boolean
      value_functions:
        type: object
        additionalProperties: false
        required: [samples, bits, plain, interpolation, tile, starts_per_axis, fig2_15, fig2_17]
        properties:
          samples:
            description: l, Monte Carlo samples of the next state per action (Eq. 2.19).
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: integer, minimum: 1, maximum: 100000}
          bits:
            description: z, bits per recorded value (Sec. 2.4.2).
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: integer, minimum: 1, maximum: 32}
          plain: {$ref: "#/$defs/sizes", description: "sqrt N of the plain value functions (each a puddle.n)."}
          interpolation: {$ref: "#/$defs/sizes", description: "sqrt N of the interpolated value functions (each a puddle.n)."}
          tile: {$ref: "#/$defs/sizes", description: "sqrt N_tile of the tile codings (each a puddle.n)."}
          starts_per_axis:
            description: The value-function agents run from starts_per_axis^2 starts.
            type: integer
            minimum: 1
            maximum: 1000
          fig2_15: {$ref: "#/$defs/sizes", description: "N_tile drawn in Fig. 2.15 (each in tile)."}
          fig2_17: {$ref: "#/$defs/sizes", description: "N drawn in Fig. 2.17 (each a puddle.n)."}
      trees:
        type: object
        additionalProperties: false
        required: [maps, max_nodes, fig3_16]
        properties:
          maps: {$ref: "#/$defs/sizes", description: "Value functions the trees are grown from (each a puddle.n)."}
          max_nodes:
            description: N_node before the cuts runs over n 10^m up to this.
            type: integer
            minimum: 1
            maximum: 1000000
          fig3_16:
            type: object
            additionalProperties: false
            required: [n, n_nodes]
            properties:
              n: {type: integer, description: "The value function of Fig. 3.16 and Table 3.2 (one of puddle.baselines.trees.maps)."}
              n_nodes:
                description: Trees drawn, by N_node before the cuts (each n 10^m, at most max_nodes).
                type: array
                minItems: 1
                uniqueItems: true
                items: {type: integer, minimum: 1}
      peers:
        type: object
        additionalProperties: false
        required: [maps, max_leaf_nodes, compressors]
        properties:
          maps: {$ref: "#/$defs/sizes", description: "Maps the peers are made from (each in puddle.vq.maps)."}
          max_leaf_nodes:
            description: CART trees of n 10^m leaves from 2 up to this.
            type: integer
            minimum: 2
            maximum: 1000000
          compressors:
            type: array
            uniqueItems: true
            items: {enum: [zlib, lzma, zstd]}
          search:
            description: "The map search's kinds on each map, run in the simulator (results/puddle/baselines/searched/): every blocking up to full_up_to cells per axis, else the top_blockings of least normalised entropy (Eq. 4.4)."
            type: object
            additionalProperties: false
            properties:
              top_blockings: {type: integer, minimum: 1}
              full_up_to: {type: integer, minimum: 0}
      targets_minus_J_steps:
        description: -J levels [step] at which peers_smallest.csv gives each kind's smallest policy.
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0}
  blocking:
    description: Block widths (w_x, w_y) in cells; 0 means the whole axis (sqrt N), so [0, 1] is Eq. 3.31.
    type: array
    items: {type: integer, minimum: 0}
    minItems: 2
    maxItems: 2
  vq:
    description: VQ maps of the puddle world, thesis ch. 3 and Sec. 7.2.
    type: object
    additionalProperties: false
    required: [maps, blockings, distortions, n_codewords, lloyd_max_iterations, checkpoint_every_seconds, figures]
    properties:
      maps:
        description: The uncompressed maps (n = sqrt N) to compress; each must be one of puddle.n.
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer}
      blockings:
        type: array
        minItems: 1
        items: {$ref: "#/$defs/blocking"}
      distortions:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [state_value, difference_count, control_input]}
      n_codewords:
        description: N_c grid; values above a map's N_nu are skipped for that map.
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 1}
      lloyd_max_iterations: {type: integer, minimum: 1}
      other_measures_starts_per_axis:
        description: "Start points per axis for the VQ maps of the difference-count and control-input measures, which only Sec. 7.2's comparison (Fig. 7.1) runs; null: puddle.evaluation.starts_per_axis (the thesis's 1000)."
        type: [integer, "null"]
        minimum: 1
        maximum: 10000
      pilot:
        description: "Broken VQ maps run from a pilot only (sim.puddle.evaluate_screened): every stride-th start point of each axis runs first, and a map that leaves more than max_capped_share of those runs at the step cap is reported from them (n_runs says so); every other map runs all its starts, with the same result as without a pilot. null: every map from all its starts."
        type: [object, "null"]
        additionalProperties: false
        required: [stride, max_capped_share]
        properties:
          stride: {type: integer, minimum: 1}
          max_capped_share: {type: number, minimum: 0, maximum: 1}
      vqvi:
        description: Value iteration for VQ maps (Sec. 4.1.2) on the state-value, horizontal VQ maps.
        type: object
        additionalProperties: false
        required: [maps, max_sweeps, theta, fig4_7]
        properties:
          maps:
            description: Which of puddle.vq.maps (n) to run it on; it costs about a sweep of value iteration per N_c and sweep.
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: integer}
          max_sweeps: {type: integer, minimum: 1}
          theta: {type: number, exclusiveMinimum: 0}
          fig4_7:
            type: object
            additionalProperties: false
            required: [n, n_codewords]
            properties:
              n: {type: integer}
              n_codewords: {type: integer, minimum: 1}
      blocking_study:
        description: Choice of blocking (Sec. 4.2, Fig. 4.10 and 4.11); each blocking is a VQ store of the state-value distortion.
        type: object
        additionalProperties: false
        required: [in_all, fig4_10, fig4_11]
        properties:
          in_all:
            description: Whether the default target builds these figures (every blocking of fig4_11.n is a VQ store).
            type: boolean
          fig4_10:
            type: object
            additionalProperties: false
            required: [maps]
            properties:
              maps:
                type: array
                minItems: 1
                uniqueItems: true
                items: {type: integer}
          fig4_11:
            type: object
            additionalProperties: false
            required: [n, minus_J_steps, above_uncompressed]
            properties:
              n: {type: integer}
              minus_J_steps:
                description: Absolute targets for -J [step].
                type: array
                items: {type: number, exclusiveMinimum: 0}
              above_uncompressed:
                description: Targets as margins [step] over the uncompressed map's measured -J.
                type: array
                items: {type: number, minimum: 0}
      value_loss:
        description: Value lost over the map when actions change (Sec. 4.1.1, Fig. 4.1-4.3).
        type: object
        additionalProperties: false
        required: [fig4_1, fig4_2, fig4_3]
        properties:
          fig4_1:
            type: object
            additionalProperties: false
            required: [n, change]
            properties:
              n: {type: integer}
              change:
                description: The cell holding (x, y) gets this action.
                type: object
                additionalProperties: false
                required: [x, y, action]
                properties:
                  x: {type: number, minimum: 0, maximum: 1}
                  y: {type: number, minimum: 0, maximum: 1}
                  action: {enum: [left, right, down, up]}
          fig4_2:
            type: object
            additionalProperties: false
            required: [n]
            properties:
              n: {type: integer}
          fig4_3:
            type: object
            additionalProperties: false
            required: [n]
            properties:
              n: {type: integer}
      layered:
        description: Multi-layered VQ (Sec. 4.3) of the VQ maps after value iteration (needs puddle.vq.vqvi).
        type: object
        additionalProperties: false
        required: [n_layers, table4_3]
        properties:
          n_layers:
            description: 2 is the thesis's double layered (DLVQ) map; each more layer decomposes the tables again.
            type: integer
            minimum: 1
          table4_3:
            description: Table 4.3's search, N_c of the next finer map tuned against each uncompressed map.
            type: object
            additionalProperties: false
            required: [maps, n_codewords]
            properties:
              maps:
                description: Uncompressed maps (n of puddle.n, each with a finer n in puddle.n; the VQ maps come from the next finer one, horizontal blocking).
                type: array
                minItems: 1
                uniqueItems: true
                items: {type: integer}
              n_codewords:
                description: The N_c scanned in ascending order before bisection.
                type: array
                minItems: 1
                uniqueItems: true
                items: {type: integer, minimum: 1}
      checkpoint_every_seconds:
        description: Save clustering progress beside the output at least this often.
        type: number
        exclusiveMinimum: 0
      figures:
        type: object
        additionalProperties: false
        required: [fig3_10, fig7_2, fig3_13]
        properties:
          fig3_10:
            description: One map compressed with several blockings (Fig. 3.10).
            type: object
            additionalProperties: false
            required: [n, n_codewords, blockings]
            properties:
              n: {type: integer}
              n_codewords: {type: integer, minimum: 1}
              blockings: {type: array, minItems: 1, items: {$ref: "#/$defs/blocking"}}
          fig3_19:
            description: The map of this n and its VQ maps more efficient than it (Fig. 3.19); made by `snakemake thesis_figures`.
            type: object
            additionalProperties: false
            required: [n]
            properties:
              n: {type: integer}
          fig7_2:
            description: One map compressed with each distortion measure (Fig. 7.2).
            type: object
            additionalProperties: false
            required: [n, n_codewords]
            properties:
              n: {type: integer}
              n_codewords: {type: integer, minimum: 1}
          fig3_13:
            description: Visit trails on a fine grid (Fig. 3.13) of two uncompressed maps and the VQ map of Table 3.1 for the first.
            type: object
            additionalProperties: false
            required: [uncompressed, cells_per_axis]
            properties:
              uncompressed: {type: array, minItems: 2, maxItems: 2, items: {type: integer}}
              cells_per_axis: {type: integer, minimum: 1, maximum: 1000}
  ball:
    description: RoboCup going to ball, thesis Sec. 6.2.
    type: object
    additionalProperties: false
    required: [in_all, grid, final_rule, tables, initial_values, max_sweeps, evaluation, vq, conditions]
    properties:
      in_all: {type: boolean, description: "Whether the default target builds the ball tables and figures."}
      grid: {enum: [thesis, coarse], description: "Table 6.1's grid or a coarse one for tests."}
      final_rule: {enum: [union, intersection], description: "Reading of S_robot_f1 (Eq. 6.5)."}
      off_field:
        description: "States whose ball lies off the field (Sec. 6.2 is silent; NOTES.md). Default {states: leave, test: corners, zero_distortion: true}."
        type: object
        additionalProperties: false
        properties:
          states: {enum: [leave, forbid, teleport], description: "leave: ordinary states (Sec. 6.2 as printed); forbid: no action may enter one (R = -inf); teleport: Sec. 6.4.4's virtual state (r to the outermost inner interval on the field, no reward)."}
          test: {enum: [corners, centre], description: "Off the field at all 32 corners of the cell (Sec. 6.4.4's test) or at its centre."}
          zero_distortion: {type: boolean, description: "The VQ maps' state-value distortion is zero on them (as the Acrobot's hopeless states)."}
      off_field_readings:
        description: "Readings measured side by side by the on-demand target ball_off_field (results/ball/off_field_readings.csv); each as off_field."
        type: array
        items:
          type: object
          additionalProperties: false
          required: [states, test]
          properties:
            states: {enum: [leave, forbid, teleport]}
            test: {enum: [corners, centre]}
      mapsearch:
        description: "On demand (snakemake mapsearch_ball): every map kind searched on the map for each loss [steps of -J], the chosen map checked in the ball's simulator."
        type: object
        additionalProperties: false
        required: [losses]
        properties:
          losses: {$ref: "#/$defs/mapsearch_losses"}
      thesis_map:
        description: "The thesis's VQ map (Sec. 6.2.6) evaluated as a target (results/ball/thesis_map.csv)."
        type: object
        additionalProperties: false
        required: [blocking, n_codewords, n_trials]
        properties:
          blocking: {type: string, pattern: "^w\\d+-\\d+-\\d+-\\d+-\\d+$"}
          n_codewords: {type: integer, minimum: 1}
          n_trials: {type: integer, minimum: 1, description: "Starts from cells and from the field, each (issue: 5,000)."}
      tables:
        type: object
        additionalProperties: false
        required: [robot_samples, ball_samples, cutoff, seed]
        properties:
          robot_samples: {type: integer, minimum: 100, description: "Monte Carlo samples per (action, theta interval); thesis 1e5."}
          ball_samples: {type: integer, minimum: 100, description: "Samples per (action, r, phi interval); thesis 1e4."}
          cutoff: {type: number, minimum: 0, exclusiveMaximum: 0.5, description: "Transitions below this probability are dropped (thesis 0.01)."}
          seed: {type: integer, minimum: 0}
      initial_values: {enum: [zero, saturated]}
      max_sweeps: {type: integer, minimum: 1}
      evaluation:
        type: object
        additionalProperties: false
        required: [n_trials, max_steps, seed, start_distribution]
        properties:
          n_trials: {type: integer, minimum: 1, description: "Initial states (thesis 5,000)."}
          max_steps: {type: integer, minimum: 1, description: "A trial longer than this fails (thesis 100)."}
          seed: {type: integer, minimum: 0}
          start_distribution: {enum: [cells, field], description: "Random non-final cell, or robot and ball uniform on the field."}
      vq:
        type: object
        additionalProperties: false
        required: [n_parts, min_elements, max_elements, ratios]
        properties:
          n_parts: {type: integer, minimum: 1, description: "Partitions along theta (Eq. 6.13: 3); must divide the theta intervals."}
          min_elements: {type: integer, minimum: 1}
          max_elements: {type: integer, minimum: 1}
          ratios:
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0, maximum: 1}
      conditions:
        type: object
        additionalProperties: false
        required: [n_trials, seed, noise]
        properties:
          n_trials: {type: integer, minimum: 1}
          seed: {type: integer, minimum: 0}
          noise:
            type: object
            additionalProperties: false
            required: [position_mm, theta_deg, ball_distance_rel, ball_phi_deg]
            properties:
              position_mm: {type: number, minimum: 0, description: "Mean Euclidean position error (thesis 233)."}
              theta_deg: {type: number, minimum: 0, description: "Mean heading error (thesis 6.5)."}
              ball_distance_rel: {type: number, minimum: 0, description: "Mean relative ball-distance error (thesis about 0.3)."}
              ball_phi_deg: {type: number, minimum: 0}
  localisation:
    description: Monte Carlo localisation (thesis App. B, Sec. 6.1.3) and Table 6.9 under the thesis's protocol (Sec. 6.2.6); needs the ball section.
    type: object
    additionalProperties: false
    required: [in_all, landmarks, camera, sensor_model, filter, variants, errors, kidnap, protocol]
    properties:
      in_all: {type: boolean, description: "Whether the default target makes the localisation targets."}
      landmarks:
        type: object
        additionalProperties: false
        required: [poles, goals, pole_width_mm, goal_width_mm]
        properties:
          poles: {type: array, minItems: 1, items: {type: array, minItems: 2, maxItems: 2, items: {type: number}}, description: "Field positions [mm] of the poles."}
          goals: {type: array, items: {type: array, minItems: 2, maxItems: 2, items: {type: number}}, description: "Field positions [mm] of the goals, seen as wide landmarks."}
          pole_width_mm: {type: number, exclusiveMinimum: 0}
          goal_width_mm: {type: number, exclusiveMinimum: 0}
      camera:
        type: object
        additionalProperties: false
        required: [fov_deg, width_px, min_range_mm, max_range_mm, phi_sigma_deg, h_sigma_px, pan_deg, frames_per_step]
        properties:
          fov_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 180, description: "Horizontal field of view (ERS-210: 57.6)."}
          width_px: {type: integer, minimum: 1, description: "Image columns (ERS-210: 176)."}
          min_range_mm: {type: number, minimum: 0, description: "Landmarks nearer are dropped (App. B: 300)."}
          max_range_mm: {type: number, exclusiveMinimum: 0}
          phi_sigma_deg: {type: number, minimum: 0, description: "Direction error of an observation (calibrated)."}
          h_sigma_px: {type: number, minimum: 0, description: "Width error of an observation [px]."}
          pan_deg: {type: array, minItems: 1, items: {type: number, minimum: -180, maximum: 180}, description: "Head pan angles visited in turn."}
          frames_per_step: {type: integer, minimum: 1}
      sensor_model:
        type: object
        additionalProperties: false
        required: [n_measurements, seed, eps_max_deg]
        properties:
          n_measurements: {type: integer, minimum: 100, description: "Measurements of the random walk (App. B.2.4: 71,920)."}
          seed: {type: integer, minimum: 0}
          eps_max_deg: {type: number, exclusiveMinimum: 0, maximum: 180, description: "Direction errors tabulated in [-eps_max, eps_max) (a half-integer centres the 1 deg bins)."}
      filter:
        type: object
        additionalProperties: false
        required: [n_particles, alpha_th, motion_rel, motion_xy_mm, motion_theta_deg, resample_ess]
        properties:
          n_particles: {type: integer, minimum: 1, description: "N (App. B.2.4: 1,000)."}
          alpha_th: {type: number, exclusiveMinimum: 0, description: "Threshold of Eq. B.6."}
          motion_rel: {type: number, minimum: 0}
          motion_xy_mm: {type: number, minimum: 0}
          motion_theta_deg: {type: number, minimum: 0}
          resample_ess: {type: number, minimum: 0, maximum: 1}
      variants:
        type: array
        minItems: 1
        items: {enum: [uniform, plain, sensor, expansion, blend]}
      errors:
        type: object
        additionalProperties: false
        required: [n_poses, n_steps, burn_in, seed, true_motion]
        properties:
          n_poses: {type: integer, minimum: 1}
          n_steps: {type: integer, minimum: 2}
          burn_in: {type: integer, minimum: 0}
          seed: {type: integer, minimum: 0}
          true_motion: {type: array, minItems: 3, maxItems: 3, items: {type: number, minimum: 0}, description: "True motion noise: relative, mm, deg."}
      kidnap:
        type: object
        additionalProperties: false
        required: [n_runs, n_steps, kidnap_step, seed]
        properties:
          n_runs: {type: integer, minimum: 1}
          n_steps: {type: integer, minimum: 2}
          kidnap_step: {type: integer, minimum: 1}
          seed: {type: integer, minimum: 0}
      protocol:
        type: object
        additionalProperties: false
        required: [n_trials, seed, max_steps, position_mm, theta_deg, ball_phi_deg, contact_ahead_mm, contact_half_width_mm, ball_visible_phi_deg, true_motion, burn_in, vq_map, readings]
        properties:
          n_trials: {type: array, minItems: 1, items: {type: integer, minimum: 1}, description: "Trial counts; each a prefix of the largest."}
          seed: {type: integer, minimum: 0}
          max_steps: {type: integer, minimum: 1}
          position_mm: {type: number, minimum: 0}
          theta_deg: {type: number, minimum: 0}
          ball_phi_deg: {type: number, minimum: 0}
          contact_ahead_mm: {type: number, exclusiveMinimum: 0}
          contact_half_width_mm: {type: number, exclusiveMinimum: 0}
          ball_visible_phi_deg: {type: number, exclusiveMinimum: 0, maximum: 180}
          true_motion: {type: array, minItems: 3, maxItems: 3, items: {type: number, minimum: 0}}
          burn_in: {type: integer, minimum: 0}
          vq_map:
            description: "'chosen' (results/ball/chosen.json, which needs the whole VQ grid of the ball task) or a VQ map named by its blocking and N_c (the thesis's: w1-1-3-9-15, 8)."
            oneOf:
              - {const: chosen}
              - type: object
                additionalProperties: false
                required: [blocking, n_codewords]
                properties:
                  blocking: {type: string, pattern: "^w\\d+-\\d+-\\d+-\\d+-\\d+$"}
                  n_codewords: {type: integer, minimum: 1}
          readings:
            type: array
            minItems: 1
            items:
              type: object
              additionalProperties: false
              required: [mode, pose, ball_error, ball_rel]
              properties:
                mode: {enum: [strict, protocol]}
                pose: {enum: [gaussian, mcl]}
                persistence: {type: number, minimum: 0, maximum: 1}
                variant: {enum: [uniform, plain, sensor, expansion, blend]}
                ball_error: {enum: [gaussian, uniform]}
                ball_rel: {type: number, minimum: 0}
  goalkeeper:
    description: RoboCup goalkeeper, thesis App. C.
    type: object
    additionalProperties: false
    required: [in_all, grid, action_set, tables, initial_values, max_sweeps, evaluation, vq]
    properties:
      in_all: {type: boolean, description: "Whether the default target builds the goalkeeper's tables, map and figures."}
      grid: {enum: [thesis, coarse], description: "Table C.1(a)'s grid or a coarse one for tests."}
      action_set: {enum: [distinct, with_repeats], description: "Table C.3 read as 40 distinct actions, or 44 with its repeats of a34-a37."}
      tables:
        type: object
        additionalProperties: false
        required: [robot_samples, ball_samples, cutoff, seed]
        properties:
          robot_samples: {type: integer, minimum: 100, description: "Monte Carlo samples per (action, theta interval); thesis 1e5."}
          ball_samples: {type: integer, minimum: 100, description: "Samples per (action, r, phi interval); thesis 1e4."}
          cutoff: {type: number, minimum: 0, exclusiveMaximum: 0.5, description: "Transitions below this probability are dropped (thesis 0.01)."}
          seed: {type: integer, minimum: 0}
      initial_values: {enum: [zero, saturated]}
      max_sweeps: {type: integer, minimum: 1}
      evaluation:
        type: object
        additionalProperties: false
        required: [n_trials, max_steps, seed]
        properties:
          n_trials: {type: integer, minimum: 1, description: "Random starts per start set (all non-final states; ball-invisible ones)."}
          max_steps: {type: integer, minimum: 1, description: "A trial still going after this many actions times out."}
          seed: {type: integer, minimum: 0}
      vq:
        type: object
        additionalProperties: false
        required: [n_parts, min_elements, max_elements, n_blockings]
        properties:
          n_parts: {type: integer, minimum: 1, description: "Partitions along theta (as Eq. 6.13); must divide the theta intervals."}
          min_elements: {type: integer, minimum: 1, description: "Fewest elements N_eps of a blocking's vector."}
          max_elements: {type: integer, minimum: 1, description: "Most elements N_eps of a blocking's vector."}
          n_blockings: {type: integer, minimum: 1, description: "How many blockings of least entropy are compressed by PNN."}
  scoring:
    description: RoboCup scoring by two robots, thesis Sec. 6.3-6.6.
    type: object
    additionalProperties: false
    required: [in_all, grid, tables, initial_values, max_sweeps, evaluation, vi8, vq8]
    properties:
      in_all: {type: boolean, description: "Whether the default target builds the scoring tables, the 5-D map and Table 6.14."}
      vi8:
        description: The 8-D value iteration (Sec. 6.4.6), out of core and resumable.
        type: object
        additionalProperties: false
        required: [in_tables, store_dir, stop_delta_steps, max_sweeps, restart, scheduler, slabs_per_task, evaluation_sweeps]
        properties:
          in_tables: {type: boolean, description: "Whether Table 6.14's 8-D row, Tables 6.15-6.16 and Fig. 6.24 are made (they need the 8-D map)."}
          store_dir: {type: string, minLength: 1, description: "Folder of the work store and the finished store; may be outside the work tree."}
          stop_delta_steps: {type: number, minimum: 0, description: "Stop when the largest change of a sweep is at most this [steps]; 0: no value changes."}
          max_sweeps: {type: integer, minimum: 1}
          restart: {type: boolean, description: "Discard a checkpoint made by other code, tables or settings and start afresh."}
          scheduler:
            description: "null: sweep in this process; 'local:N': a Dask LocalCluster of N worker processes; else a Dask scheduler's address."
            oneOf:
              - {type: "null"}
              - {type: string, pattern: "^(local:[1-9][0-9]*|(tcp|tls|inproc|ucx)://.+)$"}
          slabs_per_task: {type: integer, minimum: 1, description: "Slabs of one Dask task."}
          evaluation_sweeps: {type: integer, minimum: 0, description: "Evaluation sweeps (the full sweep's actions kept) after each full sweep, at most; 0: full sweeps only. The same fixed point bit for bit; only the time to it changes (experiments.scoring_vi)."}
      vq8:
        description: Compression of the 8-D map by Lloyd out of core (Sec. 6.5, 7.2.4).
        type: object
        additionalProperties: false
        required: [in_scoring, n_codewords, start, compare_starts, max_iterations, checkpoint_seconds, store_dir, restart]
        properties:
          in_scoring: {type: boolean, description: "Whether the 'scoring' target makes Fig. 6.30, Tables 6.17 and 7.6 and their maps."}
          n_codewords: {type: integer, minimum: 1, maximum: 65535, description: "N_c (thesis 256); at most the grid's vectors."}
          start: {enum: [split, partition, sample], description: "Lloyd's start: doubling from one codeword, consecutive runs of vectors, or evenly spread vectors."}
          compare_starts:
            type: array
            uniqueItems: true
            items: {enum: [split, partition, sample]}
            description: "Further starts whose Fig. 6.30 curves are drawn beside."
          max_iterations: {type: integer, minimum: 1}
          checkpoint_seconds: {type: number, minimum: 0, description: "Seconds between saves of a Lloyd pass's accumulators."}
          store_dir: {type: string, minLength: 1, description: "Folder of the Lloyd work folders; may be outside the work tree."}
          restart: {type: boolean, description: "Discard a Lloyd work folder made from another map, other settings or other code and start afresh."}
      grid: {enum: [thesis, between, coarse], description: "Table 6.12's grid (610,829,100 states), half its x and y cells (47,131,875), or a coarse one (72,900) for tests."}
      tables:
        type: object
        additionalProperties: false
        required: [robot_samples, ball_samples, cutoff, seed, zeta]
        properties:
          robot_samples: {type: integer, minimum: 100, description: "Monte Carlo samples per (walk, theta interval) of P_robot."}
          ball_samples: {type: integer, minimum: 100, description: "Samples per (walk, r, phi interval) of P_ball."}
          cutoff: {type: number, minimum: 0, exclusiveMaximum: 0.5, description: "eta of Sec. 6.4.4 (thesis 0.01)."}
          seed: {type: integer, minimum: 0}
          zeta: {type: integer, minimum: 1, description: "Robot2 poses per cell of the final-state test (Sec. 6.4.3)."}
          reverse_test: {enum: [seen_majority, swap_majority, literal], description: "Which configurations are reverse states (Sec. 6.4.4; tasks.scoring's docstring): seen_majority (default) Robot1 sees the ball in more than half of the samples and is nearer on average there; swap_majority Sec. 6.4.1's rule swaps in more than half; literal the means over the samples Robot1 sees the ball in, however few."}
      initial_values: {enum: [zero, saturated]}
      max_sweeps: {type: integer, minimum: 1}
      evaluation:
        type: object
        additionalProperties: false
        required: [n_trials, max_decisions, seed]
        properties:
          n_trials: {type: integer, minimum: 1, description: "Initial states (thesis 10,000)."}
          max_decisions: {type: integer, minimum: 1, description: "A trial with more decisions fails (thesis 180)."}
          seed: {type: integer, minimum: 0}
