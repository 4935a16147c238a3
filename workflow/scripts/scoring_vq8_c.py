from pathlib import Path

from vqmdp.experiments.export_store import export_and_check
from vqmdp.jobs import setup

setup(snakemake)
export_and_check(snakemake.input.json, Path(snakemake.output.header).parent,
                 snakemake.output.check, "vq8", states="all",
                 n_points=snakemake.params.n_points)
