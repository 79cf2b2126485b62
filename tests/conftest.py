import os
import sys
from pathlib import Path

import pytest

# Deterministic, single-threaded BLAS in every test (and in subprocesses).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

REPO = Path(__file__).resolve().parents[1]
# matplotlib's config and font cache in this checkout (as the Snakefile does for the jobs): a shared
# ~/.cache/matplotlib can list fonts of another, since deleted, installation.
os.environ.setdefault("MPLCONFIGDIR", str(REPO / ".pytest_cache" / "matplotlib"))
# Shared test helpers (random_plants.py) live in tests/, the tests in tests/{unit,cases,pipeline}.
sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO


@pytest.fixture(scope="session")
def config(repo_root):
    from lmicontrol.config import load_config
    return load_config(repo_root / "config" / "config.yaml")
