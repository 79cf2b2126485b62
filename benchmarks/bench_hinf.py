"""Benchmark of the H-infinity LMI kernel and the Riccati backend (not a timed test).

Times :func:`lmicontrol.synthesis.hinf_lmi.hinfsyn_lmi` (gamma bisection,
reconstruction and verification included) on the manipulator problem of
section 5.4.1 (10 states) and the RTAC problem of section 6.3 (6 states), and
:func:`lmicontrol.synthesis.riccati.hinfsyn_riccati` where it applies (a regular
random plant) and where it does not (the two case studies).  Prints a Markdown
report; the figures in ``benchmarks/hinf_results.md`` come from it::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \\
        .venv/bin/python benchmarks/bench_hinf.py [--repeat 3]

Target: one synthesis of the manipulator problem under 2 s.
"""
from __future__ import annotations

import argparse
import copy
import platform
import time
from pathlib import Path

import numpy as np
import control

from lmicontrol.errors import LmiControlError
from lmicontrol.cases import manipulator, rtac
from lmicontrol.config import load_config
from lmicontrol.synthesis.hinf_lmi import HinfLmiOptions, hinfsyn_lmi
from lmicontrol.synthesis.riccati import hinfsyn_riccati


CONFIG = load_config(Path(__file__).resolve().parents[1] / "config" / "config.yaml")


def manipulator_plant(q2_deg=None):
    """The pipeline's mixed-sensitivity plant of section 5.4.1 (optionally at another q2)."""
    config = copy.deepcopy(CONFIG)
    if q2_deg is not None:
        config["designs"]["manip_hinf"]["q2_deg"] = q2_deg
    problem = manipulator.hinf_problem(config)
    return problem.plant, problem.extras["sizes"]


def rtac_plant():
    """The pipeline's RTAC plant of section 6.3 at the design angle."""
    problem = rtac.hinf_problem(CONFIG)
    return problem.plant, problem.extras["sizes"]


def regular_plant(seed=0):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((4, 4))
    A = A - (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(4)
    D = np.zeros((3, 3))
    D[:2, 2:] = [[1.0], [0.0]]
    D[2:, :2] = [[0.0, 1.0]]
    P = control.ss(A, rng.standard_normal((4, 3)), rng.standard_normal((3, 4)), D)
    return P, {"n_y": 1, "n_u": 1}


def _time(fn, repeat):
    times, res, err = [], None, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        try:
            res = fn()
        except LmiControlError as exc:
            err = f"{type(exc).__name__}: {str(exc).splitlines()[0][:110]}"
        times.append(time.perf_counter() - t0)
    return min(times), float(np.median(times)), res, err


def main(repeat: int = 1):
    cases = [("manipulator 5.4.1", manipulator_plant(), "thesis 0.9877; Riccati ref. 0.9838"),
             ("manipulator, q2 = 0 deg", manipulator_plant(0.0), "not in thesis"),
             ("RTAC 6.3", rtac_plant(), "thesis 0.735"),
             ("regular random (seed 0)", regular_plant(0), "")]
    print(f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
          f"repeat = {repeat} (min / median of wall times)\n")
    print("| problem | method | gamma | gamma_lmi | order | verified norm | time min (s) | time median (s) | note |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, (P, s), note in cases:
        ny, nu = s["n_y"], s["n_u"]
        runs = [("LMI (defaults)", lambda: hinfsyn_lmi(P, ny, nu)),
                ("LMI, rs_balancing=False", lambda: hinfsyn_lmi(P, ny, nu, options=HinfLmiOptions(rs_balancing=False))),
                ("Riccati (control.hinfsyn)", lambda: hinfsyn_riccati(P, ny, nu, timeout=20))]
        if name == "manipulator, q2 = 0 deg":
            runs = runs[:1]
        if name.startswith("manipulator 5.4.1"):
            t = np.ones(P.nstates)
            t[8:] = 1e-4
            runs.append(("Riccati, shift 1e-4, W2 states x1e-4",
                         lambda: hinfsyn_riccati(P, ny, nu, shift=1e-4, state_scaling=t, timeout=20)))
            runs.append(("Riccati, shift 1e-2",
                         lambda: hinfsyn_riccati(P, ny, nu, shift=1e-2, timeout=20)))
        for label, fn in runs:
            tmin, tmed, r, err = _time(fn, repeat)
            if err:
                print(f"| {name} | {label} | - | - | - | - | {tmin:.2f} | {tmed:.2f} | {err} |")
            else:
                print(f"| {name} | {label} | {r.gamma:.5f} | {r.gamma_lmi:.5f} | {r.order} | "
                      f"{r.verified_norm:.5f} | {tmin:.2f} | {tmed:.2f} | {note} |")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    main(ap.parse_args().repeat)
