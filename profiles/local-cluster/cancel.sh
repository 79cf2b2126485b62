#!/usr/bin/env bash
# Cancel command of profiles/local-cluster: Snakemake passes the job ids (the process ids printed by
# submit.sh, each the leader of its own session); stop each job's whole process group.
for id in "$@"; do
    kill -TERM -- "-$id" 2>/dev/null || true
done
