import pandas as pd

from vqmdp import plots
from vqmdp.jobs import setup

setup(snakemake)
plots.vq_size_efficiency(pd.read_csv(snakemake.input.fig3_11), snakemake.output.fig3_11,
                         "VQ maps vs uncompressed maps: state-value distortion, horizontal "
                         "blocking, PNN + Lloyd (Fig. 3.11)")
plots.distortion_measures(pd.read_csv(snakemake.input.fig7_1), snakemake.output.fig7_1)
