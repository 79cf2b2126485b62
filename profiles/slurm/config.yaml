# A SLURM cluster (snakemake-executor-plugin-slurm, pinned in requirements.lock).  From the
# repository root on the cluster's login node:
#
#   snakemake --profile profiles/slurm
#
# The default workflow profile (profiles/default: rerun-incomplete, ...) still applies.  Set your
# account and partition below (or on the command line: --default-resources slurm_account=...).
# The resources are measured (benchmarks/README.md, "Pipeline"): every job of the pipeline needs one
# core and at most ~420 MB (the polytopic synthesis 0.9 GB); the largest CPU times are the polytopic
# synthesis (51-58 s) and the mu designs and analyses (13-43 s).  They are set with generous margins, since a job killed at its
# limit costs a resubmission.
executor: slurm
jobs: 50
latency-wait: 60
# Python start-up and the parse of the Snakefile take a few seconds per job: submit the many short
# jobs (diagrams, plots, the chunks of the gamma sweep) without waiting for each.
max-jobs-per-second: 10
default-resources:
  # slurm_account: "my_account"
  # slurm_partition: "short"
  cpus_per_task: 1
  mem_mb: 1000
  runtime: 10          # minutes
set-resources:
  polytopic_synthesis:
    mem_mb: 2000
    runtime: 30
  lft_synthesis:
    runtime: 20
  missile_gs_simulation:
    runtime: 20
  rtac_gs_simulation:
    runtime: 20
  manip_lpv_simulation:
    runtime: 20
