# one reading of the ball-off-the-field states (results/ball/off_field/{reading}/vi.zarr)
from vqmdp.experiments import ball
from vqmdp.jobs import setup

setup(snakemake)
p = snakemake.params
ball.value_iterate(snakemake.input[0], snakemake.output[0], p.initial, p.max_sweeps,
                   code=p.code, off_field=dict(p.off_field))
