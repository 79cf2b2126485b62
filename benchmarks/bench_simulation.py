"""Benchmark of :func:`lmicontrol.simulation.simulate_closed_loop` (not a test).

A 10 s closed-loop run of the two-link manipulator (chapter 5) with a per-joint
PD controller with filtered derivative, ``K = 50 + 20 s / (0.02 s + 1)``, on the
error ``r - q``, the reference being a pre-filtered step to (30 deg, 60 deg)
(time constant 0.1 s).  Each integrator is timed (best of ``--repeat`` runs)
and compared with a tight Radau reference solution (rtol 1e-11, atol 1e-13) on
the 1 ms output grid.

Usage::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_simulation.py [--repeat 3]

Prints a Markdown table (copy it into ``benchmarks/simulation_results.md``).
"""
from __future__ import annotations

import argparse
import os
import platform
import time

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import control  # noqa: E402
import scipy  # noqa: E402

from lmicontrol.models import TwoLinkManipulator  # noqa: E402
from lmicontrol.simulation import LTIController, simulate_closed_loop, tracking_error  # noqa: E402

T_FINAL = 10.0
DT = 1e-3
TARGET = np.deg2rad([30.0, 60.0])


def pd_controller(kp=50.0, kd=20.0, tau=0.02) -> LTIController:
    """Per-joint ``kp + kd s / (tau s + 1)``, two decoupled copies."""
    s = control.tf("s")
    k = control.ss(kp + kd * s / (tau * s + 1))
    return LTIController(control.append(k, k))


def reference(t):
    """Step to (30 deg, 60 deg) through the pre-filter 1 / (0.1 s + 1)."""
    return TARGET * (1.0 - np.exp(-t / 0.1))


def run(arm, controller, **options):
    return simulate_closed_loop(lambda t, x, u: arm.vector_field(x, u), controller,
                                x0=np.zeros(4), t_final=T_FINAL, dt=DT,
                                output=lambda t, x: x[:2],
                                controller_input=tracking_error(reference), **options)


CASES = [
    ("trapezoidal, fixed-point, Euler start (default)", dict(method="trapezoidal")),
    ("trapezoidal, fixed-point, x_{k+1}=x_k start (thesis)",
     dict(method="trapezoidal", initial_guess="previous")),
    ("trapezoidal, modified Newton, FD Jacobian", dict(method="trapezoidal", iteration="newton")),
    ("scipy Radau, rtol 1e-8 / atol 1e-10 (default)", dict(method="scipy")),
    ("scipy Radau, rtol 1e-6 / atol 1e-8", dict(method="scipy", rtol=1e-6, atol=1e-8)),
    ("scipy BDF, rtol 1e-8 / atol 1e-10", dict(method="scipy", scipy_method="BDF")),
]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed runs per case (best is kept)")
    args = parser.parse_args(argv)

    arm = TwoLinkManipulator()
    K = pd_controller()
    reference_run = run(arm, K, method="scipy", rtol=1e-11, atol=1e-13)

    rows = []
    results = {}
    for name, options in CASES:
        best = np.inf
        for _ in range(max(args.repeat, 1)):
            start = time.perf_counter()
            res = run(arm, K, **options)
            best = min(best, time.perf_counter() - start)
        results[name] = res
        st = res.stats
        err = np.max(np.abs(res.x[:2] - reference_run.x[:2]))
        final = np.max(np.abs(res.x[:2, -1] - TARGET))
        iters = (f"{st.mean_iterations:.2f} / {st.max_iterations}"
                 if st.method.startswith("trapezoidal") else "-")
        rows.append(f"| {name} | {best:.3f} | {st.wall_time:.3f} | {st.n_steps} | {st.n_fev} | "
                    f"{st.n_lu} | {iters} | {err:.2e} | {final:.1e} |")

    trap = results[CASES[0][0]]
    radau = results[CASES[3][0]]
    agreement = np.max(np.abs(trap.x[:2] - radau.x[:2]))
    agreement_vel = np.max(np.abs(trap.x[2:] - radau.x[2:]))

    print(f"Manipulator closed loop, {T_FINAL:g} s, PD K = 50 + 20 s/(0.02 s + 1) per joint, "
          f"trapezoidal dt = {DT:g} s; best of {args.repeat} runs.")
    print(f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
          f"control {control.__version__}.")
    print()
    print("| integrator | total time [s] | integration [s] | steps | f evals | LU | "
          "iterations mean / max | max abs q error vs Radau 1e-11 [rad] | final abs q error [rad] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        print(row)
    print()
    print(f"Trapezoidal (default) vs Radau (default): max |q diff| = {agreement:.2e} rad, "
          f"max |q_dot diff| = {agreement_vel:.2e} rad/s, peak |q_dot| = "
          f"{np.max(np.abs(trap.x[2:])):.2f} rad/s, peak |u| = {np.max(np.abs(trap.u)):.1f} N m.")


if __name__ == "__main__":
    main()
