# The workflow profile Snakemake picks up by itself for every `snakemake` run of this Snakefile
# (Snakemake looks for profiles/default/ next to the Snakefile; `--workflow-profile none` ignores it).
# Command-line options override these; the cluster profiles (profiles/slurm, profiles/local-cluster)
# are given with `--profile` and add to these.

# `snakemake` alone uses both cores of the reference machine (as `snakemake -j2`).
cores: 2
# A run interrupted mid-job (Ctrl-C, a closed terminal, a killed session) leaves its jobs marked
# incomplete; without this the next run stops with IncompleteFilesException.  With it the next run
# redoes exactly those jobs (the results are byte-identical to an uninterrupted run).
rerun-incomplete: true
# A failing job prints its log (every rule logs to logs/...), not just its name.
show-failed-logs: true
# Greedy job selection instead of the default ILP scheduler.  With more ready jobs than cores
# Snakemake solves an integer program (PuLP/CBC) at every selection; on this pipeline (135 jobs,
# mostly one-core jobs of equal priority) that cost ~160 s of CPU on the two cores of the reference
# machine and made the cold run 406 s instead of 322 s (benchmarks/README.md, "Pipeline").
scheduler: greedy
# Stop at the first failure rather than building what else can be built.
keep-going: false
