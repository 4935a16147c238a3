# expect: puddle
# missing puddle: refused before any job runs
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
