# Any batch system through the cluster-generic executor:
#   snakemake --profile workflow/profiles/cluster-generic [targets] [--configfile ...]
# Needs the executor plugin: pip install -e ".[cluster]" (snakemake-executor-plugin-cluster-generic).
# The three commands are templates: Snakemake fills in {threads}, {resources.mem_mb},
# {resources.runtime} (minutes) and {name} (the rule, or the group of a group job) and appends
# the job script. As shipped they are the scripts beside this file, which run every job as a
# background process on this machine (a "cluster" of one node: tests/test_cluster.py runs the
# test config through it); for your batch system replace them, e.g.
#   PBS/Torque: qsub -V -l nodes=1:ppn={threads},mem={resources.mem_mb}mb,walltime=00:{resources.runtime}:00 -N {name}
#   SGE:        qsub -V -terse -pe smp {threads} -l h_vmem={resources.mem_mb}M,h_rt=00:{resources.runtime}:00 -N {name}
#   LSF:        bsub -n {threads} -M {resources.mem_mb} -W {resources.runtime} -J {name}
# with a submit command that prints the job id alone, a status command that prints one line,
# running, success or failed, for a job id (qstat/bjobs/sacct), and a cancel command taking
# job ids (qdel/bkill).
executor: cluster-generic
# (a bare file name is a script in this folder)
cluster-generic-submit-cmd: submit
cluster-generic-status-cmd: status
cluster-generic-cancel-cmd: cancel
jobs: 2                       # jobs submitted at once (a real cluster: 100 or more)
max-status-checks-per-second: 5
rerun-incomplete: true        # jobs resume from their checkpoints (README "Killed runs resume")
latency-wait: 30              # shared file systems show a finished job's files late
# Many short jobs go to one submission each of this many (rules' `group:`, README):
group-components:
  - "ball_pnn=27"             # ball_compress: PNN of one blocking, Eq. 6.14 (135 on the thesis grid)
  - "puddle_evaluate_vq=16"   # puddle_evaluate_vq: 10^6 starts of one VQ store's maps
