import numpy as np
import pandas as pd

from vqmdp import plots
from vqmdp.experiments import puddle, puddle_vq
from vqmdp.jobs import setup
from vqmdp.sim import puddle as sim

setup(snakemake)
table = pd.read_csv(snakemake.input.table).dropna(subset=["vq_N"])
vi, vq = snakemake.params.vi, snakemake.params.vq


def uncompressed(n):
    _, _, policy, terminal = puddle.load_solution(vi[n])
    return policy, terminal


def compressed(row):
    n = int(round(np.sqrt(row["vq_N"])))
    vqmap = puddle_vq.load_vqmaps(vq[n])[int(row["vq_n_codewords"])]
    return n, vqmap


pairs = []
for _, row in table.iterrows():
    n0 = int(round(np.sqrt(row["N"])))
    p0, t0 = uncompressed(n0)
    n1, vqmap = compressed(row)
    pairs.append(((p0, n0, t0, f"N = {n0}$^2$: {int(row['size_bits'])} bit, -J = {row['minus_J_steps']:.2f}"),
                  (vqmap.to_policy(), n1, uncompressed(n1)[1],
                   f"VQ map of N = {n1}$^2$, N_c = {vqmap.n_codewords}: {vqmap.size_bits} bit, "
                   f"-J = {row['vq_minus_J_steps']:.2f}")))
plots.map_pairs(pairs, snakemake.output.fig3_12,
                "Uncompressed maps (top) and smaller VQ maps no less efficient (bottom) (Fig. 3.12)")

trails = snakemake.params.trails
ev = snakemake.params.evaluation
starts = sim.start_points(ev["starts_per_axis"])
first, second = trails["uncompressed"]
counts = {}
p, _ = uncompressed(first)
counts[f"(i) N = {first}$^2$"] = sim.visit_counts(p, first, starts, ev["seed"], ev["max_steps"],
                                                   trails["cells_per_axis"])
row = table[table["N"] == first * first]
if len(row):
    n1, vqmap = compressed(row.iloc[0])
    counts[f"(ii) VQ map of N = {n1}$^2$, N_c = {vqmap.n_codewords}"] = sim.visit_counts(
        vqmap.to_policy(), n1, starts, ev["seed"], ev["max_steps"], trails["cells_per_axis"])
p, _ = uncompressed(second)
counts[f"(iii) N = {second}$^2$"] = sim.visit_counts(p, second, starts, ev["seed"],
                                                      ev["max_steps"], trails["cells_per_axis"])
m = trails["cells_per_axis"]
plots.visit_trails(counts, snakemake.output.fig3_13,
                   f"Trails of the agent over {len(starts):,} runs, {m}$^2$ cells (Fig. 3.13)")
