"""Scratch copies of the repository for the end-to-end tests in tests/pipeline (shared helpers)."""
import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
# What a pipeline run reads: the workflow, its config and profiles (profiles/default is picked up by
# every run, as for a user), the library.
PIPELINE_FILES = ["Snakefile", "workflow", "config", "profiles", "src"]


def make_workspace(dest: Path, extra=()) -> Path:
    """Copy the pipeline's files (and ``extra`` top-level names, e.g. ``"notebooks"``) to ``dest``."""
    dest.mkdir(parents=True, exist_ok=True)
    for name in [*PIPELINE_FILES, *extra]:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"),
                            dirs_exist_ok=True)
        else:
            shutil.copy2(src, dest / name)
    return dest


def snakemake_command(workspace: Path, *args) -> list:
    return [sys.executable, "-m", "snakemake", "--cores", "2", "--directory", str(workspace),
            "--snakefile", str(workspace / "Snakefile"), *args]


def run_snakemake(workspace: Path, *args, check=True, timeout=1800):
    proc = subprocess.run(snakemake_command(workspace, *args), cwd=workspace, capture_output=True, text=True,
                          timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}")
    return proc


def digests(workspace: Path, folders=("figures", "results")) -> dict:
    out = {}
    for folder in folders:
        for path in sorted((workspace / folder).rglob("*")):
            if path.is_file():
                out[str(path.relative_to(workspace))] = hashlib.sha256(path.read_bytes()).hexdigest()
    return out
