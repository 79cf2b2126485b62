"""Speed of the nonlinear LPV run of Figure 5.26 (issue 10; not a test).

The nonlinear manipulator plus the pre-filter of (5.4.18), scheduled polytopic
controller ``u = K(p(x)) [e; q_dot]`` of ``designs/manip_lpv`` (or
``manip_lpv_exact``), from (0, 0) to (30 deg, 60 deg), 10 s simulated.  The
closed loop is stiff (controller poles down to about -1e7 rad/s next to
closed-loop modes near -1e-4), which is what made the thesis's run take three
days.  Cases, each compared with a tight Radau reference on the 1 ms grid:

* adaptive stiff solvers (BDF, Radau) with the semi-analytic Jacobian
  :func:`lmicontrol.cases.manipulator.nonlinear_closed_loop_jacobian`;
* the fixed-step trapezoidal rule of section 2.5 with Newton iteration at the
  pipeline's dt, with that Jacobian and with forward differences, and at the
  dt that matches the adaptive solver's accuracy;
* the thesis's scheme, trapezoidal rule with fixed-point iteration (2.5.3):
  it converges only for ``dt |lambda_max| / 2 < 1``, so the largest dt that
  converges is found on a 5 ms run and the 10 s cost is extrapolated.

Usage::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 PYTHONPATH=src \\
        .venv/bin/python benchmarks/bench_lpv_simulation.py [--design manip_lpv] [--controller K.npz]

``--controller`` takes stacked vertex matrices ``A, B, C, D`` (npz); otherwise
the design is synthesized first (about a minute).  Prints a Markdown table
(copy it into ``benchmarks/simulation_results.md``).
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402
import control  # noqa: E402

from lmicontrol.config import load_config  # noqa: E402
from lmicontrol.errors import SimulationError  # noqa: E402
from lmicontrol.cases.manipulator import manip_lpv_design, manip_lpv_nonlinear, manip_lpv_problem  # noqa: E402

CONFIG = Path(__file__).resolve().parents[1] / "config" / "config.yaml"


def run(problem, K, settings, repeat=1, jacobian=True):
    best, out = np.inf, None
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        out = manip_lpv_nonlinear(problem, K, settings, jacobian=jacobian)
        best = min(best, time.perf_counter() - t0)
    print(f"  ... {settings.get('method')} {settings.get('scipy_method', settings.get('iteration'))} "
          f"dt {settings.get('dt')} t_final {settings.get('t_final')}: {best:.2f} s", file=sys.stderr, flush=True)
    return out[0], out[1], best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--design", default="manip_lpv")
    ap.add_argument("--controller", default=None, help="npz with stacked vertex A, B, C, D")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--reference-cache", default=None, help="npz to store / reuse the Radau reference run")
    args = ap.parse_args(argv)
    config = load_config(CONFIG)
    problem = manip_lpv_problem(config, args.design)
    if args.controller:
        with np.load(args.controller) as data:
            K = tuple(np.asarray(data[k], float) for k in "ABCD")
    else:
        problem_s = replace(problem, options=replace(problem.options, frozen_points=0))
        design = manip_lpv_design(problem_s, quadstab=False)
        K = tuple(np.stack([np.asarray(M, float) for M in mats])
                  for mats in zip(*[control.ssdata(Ki) for Ki in design.result.vertex_controllers]))
    poles = np.concatenate([np.linalg.eigvals(A) for A in K[0]])
    base = dict(config["designs"][args.design]["nonlinear"])
    print(f"{args.design}: 10 s nonlinear run (0, 0) -> (30, 60) deg; controller poles "
          f"{poles.real.min():.3g} ... {poles.real.max():.3g} rad/s; "
          f"{platform.processor() or platform.machine()}, Python {platform.python_version()}\n")
    # atol below ~1e-9 is under the rounding noise of the stiff controller rows (|A_K x_K| ~ 1e7 cancelling):
    # Radau then crawls (measured: 7400 steps for 1 s at atol 1e-10, 680 at 1e-9)
    ref_settings = dict(base, method="scipy", scipy_method="Radau", rtol=1e-10, atol=1e-9)
    if args.reference_cache and Path(args.reference_cache).exists():
        with np.load(args.reference_cache) as data:
            ref = SimpleNamespace(t=data["t"], x=data["x"], stats=SimpleNamespace(n_steps=int(data["n_steps"])))
            t_ref = float(data["wall"])
    else:
        ref, _, t_ref = run(problem, K, ref_settings)
        if args.reference_cache:
            np.savez(args.reference_cache, t=ref.t, x=ref.x, n_steps=ref.stats.n_steps, wall=t_ref)

    def err(res):
        """max |q - q_ref| on the reference's 1 ms grid (finer trapezoidal grids contain it)."""
        q = np.vstack([np.interp(ref.t, res.t, res.x[i]) for i in range(2)])
        return float(np.rad2deg(np.max(np.abs(q - ref.x[:2]))))

    rows = [("scipy Radau, rtol 1e-10 / atol 1e-9 (reference)", ref, t_ref, 0.0)]
    cases = [("scipy BDF, rtol 1e-6 / atol 1e-8, semi-analytic Jacobian",
              dict(base, method="scipy", scipy_method="BDF", rtol=1e-6, atol=1e-8), True),
             ("scipy Radau, rtol 1e-6 / atol 1e-8, semi-analytic Jacobian",
              dict(base, method="scipy", scipy_method="Radau", rtol=1e-6, atol=1e-8), True),
             (f"trapezoidal/Newton, dt = {base['dt']:g} (pipeline), semi-analytic Jacobian", dict(base), True),
             (f"trapezoidal/Newton, dt = {base['dt']:g}, forward-difference Jacobian", dict(base), False)]
    for name, settings, jac in cases:
        res, _, t = run(problem, K, settings, args.repeat, jac)
        rows.append((name, res, t, err(res)))
    target = rows[1][3]
    for dt in (5e-4, 2.5e-4, 1e-4, 5e-5, 2.5e-5):
        res, _, t = run(problem, K, dict(base, dt=dt), 1, True)
        rows.append((f"trapezoidal/Newton, dt = {dt:g} (first dt with an error <= BDF's)", res, t, err(res)))
        if rows[-1][3] <= target:
            break
    # the thesis's fixed-point iteration: largest converging dt on a 5 ms run, cost extrapolated to 10 s
    fp = None
    for dt in (1e-5, 1e-6, 1e-7, 5e-8):
        try:
            with np.errstate(all="ignore"):                 # the diverging iterations overflow
                res, _, t = run(problem, K, dict(base, dt=dt, t_final=5e-3, iteration="fixed-point"), 1, False)
        except SimulationError:
            continue
        fp = (dt, t * 10.0 / 5e-3)
        break
    print("| integrator | wall time (s) | steps | max abs q error vs reference (deg) |")
    print("|---|---|---|---|")
    for name, res, t, e in rows:
        print(f"| {name} | {t:.2f} | {res.stats.n_steps} | {e:.2e} |")
    if fp is None:
        print("| trapezoidal/fixed-point (thesis, (2.5.3)) | no convergence down to dt = 5e-8 | | |")
    else:
        print(f"| trapezoidal/fixed-point (thesis, (2.5.3)), largest converging dt = {fp[0]:g} | "
              f"{fp[1]:.0f} (extrapolated from 5 ms) | {int(round(10.0 / fp[0]))} | |")


if __name__ == "__main__":
    main()
