"""Benchmark of the polytopic (self-scheduled) H-infinity synthesis, section 4.2 (not a timed test).

Runs the complete synthesis (certified bisection, vertex controllers,
verification at the vertices and at ``n_verify`` seeded random frozen points)
and the quadratic-stability test (5.4.21) of the scheduled closed loop, and
prints a Markdown table::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \\
        .venv/bin/python benchmarks/bench_polytopic.py [--repeat 1] [--no-manipulator]

Cases: random affine plants with k = 0, 2, 3 parameters (1, 4, 8 vertices) and
the manipulator design of section 5.4.3 (descriptor vertex cover, 8 vertices,
thesis gamma = 1.87); a failing case is reported with its exception.
"""
from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

from lmicontrol.cases import manipulator
from lmicontrol.config import load_config
from lmicontrol.lft import AffineParameterDependentSystem
from lmicontrol.analysis.quadratic_stability import quadratic_stability
from lmicontrol.synthesis.polytopic import (
    descriptor_closed_loop_vertices, descriptor_to_polytopic, parameter_box,
    polytopic_hinf, polytopic_plant_from_affine)
from lmicontrol.synthesis.polytopic import PolytopicOptions


def polytopic_options(n_verify=20, seed=0, **fields):
    """PolytopicOptions with ``n_verify`` random frozen points and ``seed`` in the verification."""
    return PolytopicOptions(**fields).with_verify(n_points=n_verify, seed=seed)


def random_affine_system(k, seed=1, n=4):
    """Stable random plant (2 w, 1 u, 2 z, 1 y) with k parameters entering A and B1, |p_j| <= 0.3."""
    rng = np.random.default_rng(seed)
    m1, m2, p1, p2 = 2, 1, 2, 1
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)
    B = rng.standard_normal((n, m1 + m2))
    C = rng.standard_normal((p1 + p2, n))
    D = np.zeros((p1 + p2, m1 + m2))
    D[:p1, m1:] = [[1.0], [0.0]]
    D[p1:, :m1] = [[0.0, 1.0]]
    S0 = np.block([[A, B], [C, D]])
    terms = []
    for _ in range(k):
        Sj = np.zeros_like(S0)
        Sj[:n, :n] = rng.standard_normal((n, n))
        Sj[:n, n:n + m1] = 0.3 * rng.standard_normal((n, m1))
        terms.append(Sj)
    box = parameter_box([0.3] * k) if k else parameter_box(np.zeros((0, 2)))
    return AffineParameterDependentSystem(S0, terms, n, box)


def _cases(with_manipulator):
    for k in (0, 2, 3):
        system = random_affine_system(k)
        yield f"random, k = {k}", system, polytopic_plant_from_affine(system, 1, 1), None
    if with_manipulator:
        problem = manipulator.problem(load_config(Path(__file__).resolve().parents[1] / "config" / "config.yaml"),
                                      "manip_lpv")
        system, nmeas, ncon = problem.plant, problem.nmeas, problem.ncon
        plant, report = descriptor_to_polytopic(system, nmeas, ncon)
        yield "manipulator 5.4.3 (thesis 1.87)", system, plant, report


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--n-verify", type=int, default=20)
    ap.add_argument("--no-manipulator", action="store_true")
    args = ap.parse_args()
    print(f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}\n")
    print("| case | vertices | states | gamma_lmi | gamma | max verified norm | order | quadstab | "
          "synthesis time (s) | quadstab time (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, system, plant, report in _cases(not args.no_manipulator):
        nmeas, ncon = plant.nmeas, plant.ncon
        times, res, err = [], None, None
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            try:
                res = polytopic_hinf(plant, frozen_plant=None if report is None else report.frozen_plant, options=polytopic_options(n_verify=args.n_verify))
            except Exception as exc:       # report the failure, keep benchmarking
                err = exc
            times.append(time.perf_counter() - t0)
        n = plant.parts[0]["n"]
        if res is None:
            print(f"| {name} | {plant.n_vertices} | {n} | - | - | - | - | - | {min(times):.2f} | - |"
                  f"  <!-- {type(err).__name__}: {str(err)[:200]} -->")
            continue
        t0 = time.perf_counter()
        try:
            Es, As = descriptor_closed_loop_vertices(system, res, nmeas, ncon)
            qtxt = None
            for solver in ("CLARABEL", "SCS"):      # Clarabel can stop with NumericalError here too
                try:
                    qs = quadratic_stability(Es, As, solver=solver)
                    qtxt = f"Q found ({qs.relaxation}, {solver}, margin {qs.margin:.2g})"
                    break
                except Exception as exc:
                    qtxt = f"{type(exc).__name__} ({solver})"
        except Exception as exc:
            qtxt = f"{type(exc).__name__}"
        tq = time.perf_counter() - t0
        print(f"| {name} | {plant.n_vertices} | {n} | {res.gamma_lmi:.4f} | {res.gamma:.4f} | "
              f"{res.max_verified_norm:.4f} | {res.order} | {qtxt} | {min(times):.2f} | {tq:.2f} |")


if __name__ == "__main__":
    main()
