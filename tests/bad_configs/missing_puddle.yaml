# expect: puddle
# missing puddle (only the Acrobot's section given): refused before any job runs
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
