"""Critical path and parallel efficiency of a completed Snakemake run, from its ``benchmark:`` files.

Run after a cold ``snakemake -j2`` in the repository (or a copy of it)::

    python benchmarks/pipeline_timing.py [WORKDIR] [--cores 2] [--wall SECONDS]

Every rule writes a Snakemake benchmark file ``logs/benchmarks/<its log path>.tsv`` (the log path
with ``logs/`` -> ``logs/benchmarks/`` and ``.log`` -> ``.tsv``): the job's wall time ``s``, its
``cpu_time`` and ``max_rss``.  The job graph (which job's outputs another job reads) and the run's
span come from Snakemake's per-output metadata in ``.snakemake/metadata`` (rule, inputs, log, start
and end times); a job without a benchmark file counts with its metadata end - start.

Printed (Markdown): the run's wall time (``--wall``, e.g. measured with ``/usr/bin/time``, else the
metadata span), the sums of the job wall and CPU times, the parallel efficiency
``sum of job wall times / (cores * wall)``, the
critical path (the longest chain of dependent jobs: no number of cores finishes sooner than it), and
per rule the jobs, total and longest time and the largest ``max_rss`` -- the resources to ask a batch
system for (profiles/slurm).  Hand-written: Snakemake reports per-job times, not the critical path.
"""
from __future__ import annotations

import argparse
import base64
import csv
import json
from collections import defaultdict
from graphlib import TopologicalSorter
from pathlib import Path


def read_jobs(workdir: Path) -> dict:
    """``{job key: {rule, outputs, inputs, log, start, end}}`` from ``.snakemake/metadata``."""
    jobs: dict = {}
    folder = workdir / ".snakemake" / "metadata"
    for record_file in sorted(p for p in folder.rglob("*") if p.is_file()):
        # file name: the output path, urlsafe base64; long names are split into "@"-prefixed folders
        parts = record_file.relative_to(folder).parts
        output = base64.urlsafe_b64decode("".join(part.lstrip("@") for part in parts)).decode()
        record = json.loads(record_file.read_text())
        if record.get("incomplete") or record.get("starttime") is None:
            continue
        key = (record["rule"], record["job_hash"], tuple(record.get("log") or ()))
        job = jobs.setdefault(key, dict(rule=record["rule"], outputs=set(), inputs=set(record.get("input") or ()),
                                        log=list(record.get("log") or ()), start=record["starttime"],
                                        end=record["endtime"]))
        job["outputs"].add(output)
        job["start"], job["end"] = min(job["start"], record["starttime"]), max(job["end"], record["endtime"])
    return jobs


def benchmark_file(workdir: Path, log: list) -> Path | None:
    """The benchmark file of a job with log ``logs/X.log``: ``logs/benchmarks/X.tsv``."""
    if not log or not log[0].startswith("logs/") or not log[0].endswith(".log"):
        return None
    return workdir / "logs" / "benchmarks" / (log[0][len("logs/"):-len(".log")] + ".tsv")


def add_benchmarks(workdir: Path, jobs: dict) -> int:
    """Set each job's ``seconds`` (benchmark ``s``, else end - start), ``cpu`` and ``max_rss``; count files."""
    found = 0
    for job in jobs.values():
        path = benchmark_file(workdir, job["log"])
        job.update(seconds=job["end"] - job["start"], cpu=float("nan"), max_rss=float("nan"))
        if path is not None and path.is_file():
            with path.open() as f:
                row = next(csv.DictReader(f, delimiter="\t"))
            job.update(seconds=float(row["s"]), cpu=float(row["cpu_time"]), max_rss=float(row["max_rss"]))
            found += 1
    return found


def critical_path(jobs: dict) -> tuple[float, list]:
    """Longest chain of dependent jobs by summed ``seconds``: ``(length, [job keys, first to last])``."""
    producer = {out: key for key, job in jobs.items() for out in job["outputs"]}
    deps = {key: {producer[f] for f in job["inputs"] if f in producer and producer[f] != key}
            for key, job in jobs.items()}
    finish, previous = {}, {}
    for key in TopologicalSorter(deps).static_order():
        before = max(deps[key], key=lambda k: finish[k], default=None)
        finish[key] = jobs[key]["seconds"] + (finish[before] if before is not None else 0.0)
        previous[key] = before
    last = max(finish, key=finish.get)
    chain = [last]
    while previous[chain[-1]] is not None:
        chain.append(previous[chain[-1]])
    return finish[last], chain[::-1]


def report(workdir: Path, cores: int, wall: float | None) -> str:
    jobs = read_jobs(workdir)
    found = add_benchmarks(workdir, jobs)
    span = max(j["end"] for j in jobs.values()) - min(j["start"] for j in jobs.values())
    wall = span if wall is None else wall
    total = sum(j["seconds"] for j in jobs.values())
    cpu = sum(j["cpu"] for j in jobs.values() if j["cpu"] == j["cpu"])
    length, chain = critical_path(jobs)
    lines = [f"{len(jobs)} jobs ({found} with benchmark files); wall time {wall:.0f} s "
             f"(metadata span {span:.0f} s); sum of job wall times {total:.0f} s; "
             f"parallel efficiency with {cores} cores (sum of job wall times / ({cores} × wall)) "
             f"{total / (cores * wall):.0%}; sum of job CPU times {cpu:.0f} s "
             f"({cpu / (cores * wall):.0%} of {cores} cores × wall: the rest is waiting for a core "
             f"shared with other processes, or for I/O); "
             f"critical path {length:.0f} s ({length / wall:.0%} of the wall time).", "",
             "Critical path:", "", "| job | rule | s |", "| --- | --- | --- |"]
    for key in chain:
        job = jobs[key]
        lines.append(f"| {sorted(job['outputs'])[0]} | {job['rule']} | {job['seconds']:.1f} |")
    per_rule = defaultdict(list)
    for job in jobs.values():
        per_rule[job["rule"]].append(job)
    lines += ["", "Per rule (sorted by total time):", "",
              "| rule | jobs | total s | longest s | cpu s (longest job) | max_rss MB |", "| --- | --- | --- | --- | --- | --- |"]
    for rule, group in sorted(per_rule.items(), key=lambda item: -sum(j["seconds"] for j in item[1])):
        longest = max(group, key=lambda j: j["seconds"])
        rss = max(j["max_rss"] for j in group)
        lines.append(f"| {rule} | {len(group)} | {sum(j['seconds'] for j in group):.1f} | {longest['seconds']:.1f} | "
                     f"{longest['cpu']:.1f} | {rss:.0f} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("workdir", nargs="?", default=".", type=Path)
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--wall", type=float, default=None, help="measured wall time of the run (s)")
    args = parser.parse_args()
    print(report(args.workdir, args.cores, args.wall), end="")


if __name__ == "__main__":
    main()
