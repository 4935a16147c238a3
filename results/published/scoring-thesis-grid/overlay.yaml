# overlay for the full-size 8-D scoring run (issue 33); work store outside the work tree
scoring:
  grid: thesis
  vi8:
    in_tables: true
    store_dir: /work/store/thesis
    stop_delta_steps: 0
  vq8:
    in_scoring: false
    store_dir: /work/store/thesis
