from vqmdp import plots
from vqmdp.experiments import puddle, puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
n, _, policy, terminal = puddle.load_solution(snakemake.input.vi)
c = snakemake.params.n_codewords
maps = {}
for path in snakemake.input.vq:
    measure = puddle_vq.store.read_attrs(path)["measure"]
    maps[f"{measure.replace('_', ' ')}, N_c = {c}"] = puddle_vq.load_vqmaps(path)[c]
plots.measure_maps(policy, terminal, n, maps, snakemake.output[0],
                   f"The N = {n}$^2$ map compressed with each distortion measure; strips: the "
                   "cluster of each vector (Fig. 7.2)")
