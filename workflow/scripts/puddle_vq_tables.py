import pandas as pd

from vqmdp.experiments import puddle_vq
from vqmdp.jobs import setup

setup(snakemake)
vq = pd.read_csv(snakemake.input.vq)
plain = puddle_vq.uncompressed_table(snakemake.input.plain)
puddle_vq.fig3_11_table(vq, plain, snakemake.output.fig3_11)
puddle_vq.effective_compression(vq, plain, snakemake.output.table3_1)
puddle_vq.distortion_comparison(vq, plain, snakemake.output.fig7_1)
