"""Determinism: pinned BLAS threads (the provenance of every result is in :mod:`lmicontrol.provenance`).

Random draws are seeded where they happen (``np.random.default_rng(seed)`` with
``numerics/random_seed`` of the config).  :func:`on_fresh_thread` runs a computation
whose result would otherwise depend on the main thread's randomized stack layout.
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


def on_fresh_thread(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` run on a new thread: its result, or its exception re-raised here.

    For library code whose floating-point result depends on where the caller's
    stack lies.  The main thread's stack start is randomized per process; a new
    thread's stack is a fresh mapping, laid out the same in every run.  The case
    here: MINPACK's ``lmder`` as scipy 1.17 builds it (behind
    ``least_squares(method="lm")``, used by the D-scale fit) stops at another
    point, 2.3e-8 away, for the same inputs in about 40 % of processes on the
    main thread; on a new thread it returned the same bits in 40 of 40
    processes (benchmarks/reproducibility.md).
    """
    import threading
    out = {}

    def run():
        try:
            out["value"] = fn(*args, **kwargs)
        except BaseException as exc:          # re-raised in the caller's thread
            out["error"] = exc

    worker = threading.Thread(target=run, name="lmicontrol-fresh-stack")
    worker.start()
    worker.join()
    if "error" in out:
        raise out["error"]
    return out["value"]
