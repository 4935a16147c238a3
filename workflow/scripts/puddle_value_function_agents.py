from vqmdp.experiments import puddle_baselines
from vqmdp.jobs import setup

setup(snakemake)
p = snakemake.params
puddle_baselines.evaluate_value_functions(snakemake.wildcards.kind, snakemake.input.source,
                                          snakemake.output[0], p.samples, p.bits,
                                          p.starts_per_axis, p.seed, p.max_steps, code=p.code)
