"""Determinism: pinned BLAS threads (the provenance of every result is in :mod:`lmicontrol.provenance`).

Random draws are seeded where they happen (``np.random.default_rng(seed)`` with
``numerics/random_seed`` of the config).
"""
from __future__ import annotations

import os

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
