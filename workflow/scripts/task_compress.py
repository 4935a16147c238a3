from vqmdp.experiments import task_vq
from vqmdp.jobs import setup

setup(snakemake)
vq = dict(snakemake.params.vq)
task_vq.compress(snakemake.input.mdp, snakemake.input.vi, snakemake.output[0],
                 snakemake.params.widths, vq["n_codewords"], vq.get("distortion", "state_value"),
                 int(vq["lloyd_max_iterations"]), vq.get("vqvi"), int(vq.get("n_layers", 2)),
                 spec=dict(snakemake.params.spec))
