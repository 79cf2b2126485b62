"""Determinism: pinned BLAS threads and the provenance of every result.

Random draws are seeded where they happen (``np.random.default_rng(seed)`` with
``numerics/random_seed`` of the config).
"""
from __future__ import annotations

import os
import platform
import sys

THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                    "BLIS_NUM_THREADS", "NUMEXPR_NUM_THREADS", "VECLIB_MAXIMUM_THREADS")


def pin_threads(n: int = 1) -> None:
    """Pin BLAS/OpenMP thread pools to ``n`` threads.

    Sets the environment (for child processes and libraries not loaded yet) and,
    through threadpoolctl, the pools already loaded.  Multithreaded BLAS reductions
    are not bitwise reproducible, so results are only byte-identical when pinned.
    """
    for var in THREAD_VARIABLES:
        os.environ[var] = str(n)
    try:
        from threadpoolctl import threadpool_limits
        threadpool_limits(n)
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        pass


PACKAGES = ("numpy", "scipy", "cvxpy", "clarabel", "scs", "control", "slycot",
            "matplotlib", "snakemake", "jupytext", "pyyaml", "jsonschema", "threadpoolctl", "lmicontrol")


def environment_report() -> dict:
    """Python, platform, package versions and BLAS configuration, for ``results/environment.json``."""
    from importlib import metadata
    versions = {}
    for pkg in PACKAGES:
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            versions[pkg] = None
    blas = []
    try:
        from threadpoolctl import threadpool_info
        import numpy  # noqa: F401  (loads BLAS so that it is reported)
        import scipy.linalg  # noqa: F401
        for pool in threadpool_info():
            blas.append({k: pool.get(k) for k in ("user_api", "internal_api", "version", "num_threads")})
        blas.sort(key=lambda d: (str(d["internal_api"]), str(d["version"])))
    except ImportError:  # pragma: no cover
        pass
    return {
        "python": sys.version.split()[0],
        "implementation": platform.python_implementation(),
        "machine": platform.machine(),
        "system": platform.system(),
        "packages": versions,
        "blas": blas,
        "thread_environment": {v: os.environ.get(v) for v in THREAD_VARIABLES},
    }
