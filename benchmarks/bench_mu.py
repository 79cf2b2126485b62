"""Timing of the mu analysis and D-K iteration components (not a test).

Prints a Markdown table::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_mu.py

Cases: mu bounds of random complex matrices for an all-full structure (fast
path: Osborne + BFGS + power iteration) and for the block layout of thesis
5.4.2 (two repeated 2x2 scalars, treated as complex, a 2x2 full block and a
performance block: LMI path); a 100-point frequency sweep; a worst-case gain
curve point; and the D-K iteration of ``tests/unit/test_dk_iteration.py``.
"""
from __future__ import annotations

import platform
import time

import numpy as np
import control

from lmicontrol.analysis.mu import BlockStructure, mu_bounds, mu_frequency_response, worst_case_gain
from lmicontrol.synthesis.dk_iteration import DKOptions, dk_iteration


def _cm(rng, n, m):
    return rng.standard_normal((n, m)) + 1j * rng.standard_normal((n, m))


def _timeit(fn, repeat=1):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def siso_dk_plant():
    s = control.tf("s")
    G = 3 / (s ** 2 + 0.4 * s + 1)
    WU = 0.2 * (s / 0.5 + 1) / (s / 20 + 1)
    WP = 0.4 * (s / 2 + 1) / (s + 0.02)
    one, zero = control.tf([1], [1]), control.tf([0], [1])
    rows = [[zero, zero, WU], [WP * G, WP, WP * G], [G, one, G]]
    P = control.tf([[np.atleast_1d(e.num[0][0]) for e in r] for r in rows],
                   [[np.atleast_1d(e.den[0][0]) for e in r] for r in rows])
    return control.minreal(control.ss(P), verbose=False)


def main():
    rng = np.random.default_rng(0)
    rows = []
    full3 = BlockStructure.from_mussv([[1, 1], [2, 2], [2, 1]])
    mats = [_cm(rng, full3.n_z, full3.n_w) for _ in range(50)]
    t, res = _timeit(lambda: [mu_bounds(M, full3) for M in mats])
    gap = max((r.upper - r.lower) / r.upper for r in res)
    rows.append(("mu_bounds, 3 full blocks (5x4), per matrix", t / 50, f"max gap {gap:.1e} over 50"))
    s542 = BlockStructure.from_mussv([[2, 0], [2, 0], [2, 2], [2, 2]])
    mats = [_cm(rng, s542.n_z, s542.n_w) for _ in range(10)]
    t, res = _timeit(lambda: [mu_bounds(M, s542) for M in mats])
    gap = max((r.upper - r.lower) / r.upper for r in res)
    rows.append(("mu_bounds, 5.4.2 layout (2 repeated 2x2 + 2 full 2x2), per matrix", t / 10,
                 f"max gap {gap:.1e} over 10 (LMI path)"))
    P = siso_dk_plant()
    omega = np.logspace(-2, 3, 100)
    t0 = time.perf_counter()
    dk = dk_iteration(P, BlockStructure.from_mussv([[1, 1], [1, 1]]), 1, 1, DKOptions(d_order=1, max_iter=3),
                      omega=np.logspace(-2, 3, 30))
    t_dk = time.perf_counter() - t0
    peaks = ", ".join(f"{h.mu_peak_upper:.3f}" for h in dk.history)
    N = dk.closed_loop
    t, fr = _timeit(lambda: mu_frequency_response(N, omega, BlockStructure.from_mussv([[1, 1], [1, 1]])))
    rows.append(("mu_frequency_response, 2 scalar blocks, 100 frequencies", t, f"peak {fr.peak_upper:.4f}"))
    t, wc = _timeit(lambda: worst_case_gain(N, BlockStructure.from_mussv([[1, 1]]), 0.5, omega))
    rows.append(("worst_case_gain, alpha = 0.5, 100 frequencies", t,
                 f"upper {wc.upper:.4f}, achieved {wc.lower:.4f} at {wc.frequency:.3g} rad/s"))
    rows.append((f"dk_iteration, SISO test plant (4 states), d_order 1, 30 freqs, {len(dk.history)} K-steps",
                 t_dk, f"peak mu per iteration {peaks}; best {dk.mu_peak:.4f} (iteration {dk.best_iteration})"))
    print(f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}\n")
    print("| case | time (s) | result |")
    print("|---|---:|---|")
    for name, t, note in rows:
        print(f"| {name} | {t:.4f} | {note} |")


if __name__ == "__main__":
    main()
