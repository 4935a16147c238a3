import pandas as pd

from vqmdp.jobs import setup
from vqmdp.plots import puddle as puddle_plots

setup(snakemake)
puddle_plots.vq_size_efficiency(pd.read_csv(snakemake.input.fig3_11), snakemake.output.fig3_11,
                                "VQ maps vs uncompressed maps: state-value distortion, horizontal "
                                "blocking, PNN + Lloyd (Fig. 3.11)")
puddle_plots.distortion_measures(pd.read_csv(snakemake.input.fig7_1), snakemake.output.fig7_1)
