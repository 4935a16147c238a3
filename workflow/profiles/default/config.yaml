# Local runs: snakemake --workflow-profile workflow/profiles/default
# Jobs resume from their checkpoints, so rerunning the ones a kill left incomplete is safe.
cores: 2
rerun-incomplete: true
