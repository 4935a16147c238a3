# Slurm: snakemake --profile workflow/profiles/slurm [targets] [--configfile ...]
# Needs the executor plugin: pip install -e ".[cluster]" (snakemake-executor-plugin-slurm).
# Run Snakemake itself on the login node (in tmux/screen: it runs until the last job ends);
# each job is one sbatch submission sized by the rule's threads, mem_mb and runtime
# (Snakefile rules, workflow/rules/common.smk "Resources").
executor: slurm
jobs: 200                     # jobs queued or running at once
rerun-incomplete: true        # jobs resume from their checkpoints (README "Killed runs resume")
latency-wait: 60              # shared file systems show a finished job's files late
retries: 1                    # once more after a failed or timed-out job (it resumes)
slurm-logdir: .snakemake/slurm_logs   # each job's sbatch log (the plugin's default, named here)
# Many short jobs go to one submission each of this many (rules' `group:`, README):
group-components:
  - "ball_pnn=27"             # ball_compress: PNN of one blocking, Eq. 6.14 (135 on the thesis grid)
  - "puddle_evaluate_vq=16"   # puddle_evaluate_vq: 10^6 starts of one VQ store's maps
# Your site's partition and account (sinfo -s; sacctmgr show associations user=$USER):
# unset, the plugin takes the cluster's default partition and guesses your account.
# default-resources:
#   slurm_partition: "compute"
#   slurm_account: "proj-123"
# Array jobs for the rules with many jobs of one kind (sbatch --array), e.g.:
# slurm-array-jobs: "ball_compress,puddle_evaluate_vq"
# slurm-array-limit: 1000
# The 8-D scoring value iteration runs for days and resumes from its batches: give it the
# longest partition your site has (`retries` resubmits it and it goes on where it was):
# set-resources:
#   scoring_value_iteration_8d:
#     slurm_partition: "long"
