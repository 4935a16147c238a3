"""The parts of benchmarks/bench_dp.py: mdps (the MDPs it solves), ours (our value iteration,
timed), peers (the tools a user would pick instead, with their adapters and shims), floors
(the memory bandwidth, the bytes of a sweep and the floor kernels), compare (every method on
one MDP, the rows of dp.csv) and report (dp.csv, dp.md and its acceptance table)."""
