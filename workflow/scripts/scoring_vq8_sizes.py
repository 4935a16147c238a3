import pandas as pd

from vqmdp.experiments import scoring_vq
from vqmdp.jobs import setup
from vqmdp.tasks.scoring import GRIDS

setup(snakemake)
pd.DataFrame(scoring_vq.size_table(GRIDS[snakemake.params.grid])).to_csv(
    snakemake.output[0], index=False, float_format="%.6g")
