from vqmdp.experiments import puddle_baselines
from vqmdp.jobs import setup

setup(snakemake)
by_n = {int(p.split("/n~")[1].split("/")[0]): p for p in snakemake.input.vq}
vq = {(n, c): by_n[n] for n, c in puddle_baselines.TABLE3_2_VQ if n in by_n}
puddle_baselines.table3_2(snakemake.input.trees, snakemake.params.n_nodes, vq,
                          snakemake.params.maps, snakemake.output[0])
