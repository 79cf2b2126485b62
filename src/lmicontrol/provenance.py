"""Provenance of every result: Python, platform, package versions and BLAS libraries (``results/environment.json``)."""
from __future__ import annotations

import contextlib
import os
import platform
import sys

from .reproducibility import THREAD_VARIABLES

__all__ = ["PACKAGES", "environment_report"]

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
        # load the BLAS of every numerical package the pipeline uses, so that each is reported
        # (slycot bundles its own, used by the SLICOT norms of python-control)
        import numpy  # noqa: F401
        import scipy.linalg  # noqa: F401
        with contextlib.suppress(ImportError):
            import slycot  # noqa: F401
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
