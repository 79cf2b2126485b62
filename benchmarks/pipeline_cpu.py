"""CPU time of every job of a Snakemake run, and of Snakemake's own process.

Run in a checkout (for a cold run: a fresh clone, nothing built yet)::

    python benchmarks/pipeline_cpu.py [WORKDIR] [--tsv FILE] [-- SNAKEMAKE ARGS ...]

Snakemake (default arguments ``-j2``) runs inside this process, so its own CPU time
(parsing, scheduling, metadata) is measured apart from its children's.  Every
Python process the run starts gets a ``sitecustomize`` on ``PYTHONPATH`` that
appends, at exit, its own CPU time (user + system) and the job's first output
file to a TSV; the job's script is named by Snakemake's temporary copy of it
(``.snakemake/scripts/tmp<random>.<script>.py``).  Why not the ``benchmark:``
files: their ``cpu_time`` samples the job's process tree every 0.5 s and then
every 30 s and misses the last interval, so it under-reports most jobs
(benchmarks/README.md, "Pipeline").  Hand-written: Snakemake reports no
per-job CPU time of its own.

Printed (Markdown): the wall time, Snakemake's own CPU, the sum of the jobs' CPU,
the rest of the children's CPU (shells, interpreter shut-down), and per script the
jobs, their total and their largest CPU time.
"""
from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

HOOK = '''\
import atexit, os, resource, sys

def _lmicontrol_job_cpu():
    usage = resource.getrusage(resource.RUSAGE_SELF)
    job = getattr(sys.modules.get("__main__"), "snakemake", None)
    try:
        output = str(list(job.output)[0]) if job is not None and len(job.output) else ""
    except Exception:
        output = ""
    script = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "-"
    with open(os.environ["LMICONTROL_JOB_CPU"], "a") as f:
        f.write(f"{script}\\t{output}\\t{usage.ru_utime + usage.ru_stime:.3f}\\n")

atexit.register(_lmicontrol_job_cpu)
'''


def script_name(tmp_name: str) -> str:
    """``tmpab12cd.fig6_5.py`` -> ``fig6_5`` (Snakemake's temporary copy of a workflow script)."""
    parts = tmp_name.split(".")
    return parts[1] if len(parts) >= 3 and parts[0].startswith("tmp") else tmp_name


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("workdir", nargs="?", default=".")
    parser.add_argument("--tsv", help="keep the per-process records here (default: a temporary file)")
    args, rest = parser.parse_known_args(argv)
    snakemake_args = [a for a in rest if a != "--"] or ["-j2"]
    os.chdir(args.workdir)
    hook_dir = tempfile.mkdtemp(prefix="lmicontrol_job_cpu_")
    Path(hook_dir, "sitecustomize.py").write_text(HOOK)
    tsv = Path(args.tsv or Path(hook_dir, "jobs.tsv")).resolve()
    tsv.write_text("")
    os.environ["LMICONTROL_JOB_CPU"] = str(tsv)
    os.environ["PYTHONPATH"] = os.pathsep.join([hook_dir] + [p for p in [os.environ.get("PYTHONPATH")] if p])

    from snakemake.cli import main as snakemake_main
    start = time.perf_counter()
    try:
        snakemake_main(snakemake_args)
        code = 0
    except SystemExit as exc:
        code = int(exc.code or 0)
    wall = time.perf_counter() - start
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    own_cpu = own.ru_utime + own.ru_stime
    children_cpu = children.ru_utime + children.ru_stime

    per_script: dict = defaultdict(list)
    for line in tsv.read_text().splitlines():
        script, output, cpu = line.split("\t")
        per_script[script_name(script)].append((float(cpu), output))
    jobs_cpu = sum(c for rows in per_script.values() for c, _ in rows)
    n_jobs = sum(len(rows) for rows in per_script.values())
    print(f"snakemake {' '.join(snakemake_args)} in {Path.cwd()}: exit code {code}, wall time {wall:.1f} s; "
          f"Snakemake's own CPU {own_cpu:.1f} s; {n_jobs} Python job processes, {jobs_cpu:.1f} s of CPU; "
          f"other children (shells, interpreter shut-down) {children_cpu - jobs_cpu:.1f} s; "
          f"all CPU {own_cpu + children_cpu:.1f} s = {(own_cpu + children_cpu) / wall:.2f} cores on average.\n")
    print("| script | jobs | CPU s | largest job CPU s | largest job (first output) |")
    print("| --- | --- | --- | --- | --- |")
    for script, rows in sorted(per_script.items(), key=lambda kv: -sum(c for c, _ in kv[1])):
        top = max(rows)
        print(f"| {script} | {len(rows)} | {sum(c for c, _ in rows):.1f} | {top[0]:.1f} | {top[1]} |")
    return code


if __name__ == "__main__":
    sys.exit(main())
