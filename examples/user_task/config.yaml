# The worked example: one new task (brake.py) through the whole chain, nothing else.
#   snakemake --cores 2 --configfile examples/user_task/config.yaml
# writes results/task/brake/{summary.csv, smallest.csv, size_return.png} (seconds).
puddle:
  in_all: false                  # the default config's puddle world is not made
tasks:
  in_all: true
  defs:
    brake:
      module: examples/user_task/brake.py   # a file (or a dotted module); factory: task
      params: {n_x: 24, n_v: 24, samples_per_axis: 3}
      value_iteration: {theta: 1.0e-6, max_sweeps: 100000}
      vq:
        blockings: [[1, 0], [2, 4]]          # widths per axis (x, v); 0 = the whole axis
        n_codewords: [1, 2, 3, 4, 6, 8]
        distortion: state_value
        lloyd_max_iterations: 50
        vqvi: {method: monotone, max_sweeps: 20}
        n_layers: 2
      evaluation: {episodes: 1000, seed: 0}
