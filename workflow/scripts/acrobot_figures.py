from vqmdp import store
from vqmdp.experiments import acrobot, acrobot_figures, acrobot_vq
from vqmdp.jobs import setup
from vqmdp.plots import acrobot as acrobot_plots

setup(snakemake)
out = snakemake.output
grid, policy = acrobot.load_policy(snakemake.input.vi)
V = store.read_array(snakemake.input.vi, "V")
acrobot_plots.slices(grid, policy, V, "link 1 trails down (Fig. 5.2)", out.fig5_2,
                     theta1_deg=0, theta2_deg=range(0, 110, 10))
acrobot_plots.slices(grid, policy, V, "link 1 swings upward (Fig. 5.3)", out.fig5_3,
                     theta1_deg=170, theta2_deg=range(150, 360, 20))
acrobot_plots.motion(grid, policy, (0.0, 0.0, 0.0, 0.0), "Motion from (0, 0, 0, 0) (Fig. 5.4)",
                     out.fig5_4)
acrobot_plots.motion(grid, policy, (0.1, 0.0, 0.0, 0.0), "Motion from (0.1 deg, 0, 0, 0) (Fig. 5.5)",
                     out.fig5_5)
acrobot_figures.fig5_6(snakemake.input.vi, snakemake.params.motion_starts, out.fig5_6)
_, maps = acrobot_vq.load_vqmaps(snakemake.input.vq)
c = snakemake.params.motion_n_codewords
# Fig. 5.13 stands in Sec. 5.4 among the N_c = 1 map's figures: read as that VQ map's motion
acrobot_plots.motion(grid, maps[c].to_policy(), (0.0, 0.0, 0.0, 0.0),
                     f"Motion from (0, 0, 0, 0) with the N_c = {c} VQ map (Fig. 5.13)", out.fig5_13)
acrobot_plots.records(grid, {"uncompressed": policy, f"N_c = {c}": maps[c].to_policy()},
                      [(0.0, 0.0, 0.0, 0.0), (1.0, -1.0, 0.0, 0.0)], out.fig5_14)
