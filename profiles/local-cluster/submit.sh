#!/usr/bin/env bash
# Submit command of profiles/local-cluster (cluster-generic executor): Snakemake calls it with the
# job script as the last argument and reads the job id from the first line printed.  The job runs in
# the background as its own session (setsid), its output in logs/local-cluster/<job script>.out;
# the executor learns of its end from the jobfinished/jobfailed markers the job script writes.
set -euo pipefail
jobscript="${*: -1}"
mkdir -p logs/local-cluster
out="logs/local-cluster/$(basename "$jobscript" .sh).out"
setsid bash "$jobscript" > "$out" 2>&1 < /dev/null &
echo "$!"
