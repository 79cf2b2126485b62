"""Readings of the lost Figures 5.22/5.23 measured with the polytopic kernel (issue 10; not a test).

The thesis prints "8 vertex systems, each system having 12 states, 4 inputs and
2 outputs ... gamma = 1.87" (section 5.4.3) but not the interconnection.  Each
row below is one reading of it -- which signals the controller measures, and
where W2 sits -- solved with the project's polytopic kernel on the same
descriptor plant (T = 1e-3, w = r, z = [W1 e; W2 u], Table 5.2 box, weights of
``designs/manip_lpv``), plus the exact covers of ``manip_lpv_exact``::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 PYTHONPATH=src \\
        .venv/bin/python benchmarks/bench_polytopic_readings.py [--rs-bound 1e5] [--only e,e+q_dot]

Prints a Markdown table (copy it into ``benchmarks/polytopic_results.md``).
Readings that fail (solver or verification) are reported with the exception.
"""
from __future__ import annotations

import argparse
import os
import platform
import re
import time
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from lmicontrol.config import load_config  # noqa: E402
from lmicontrol.cases.manipulator import (ManipLpvOptions, manip_lpv_design,  # noqa: E402
                                          manip_lpv_problem_from_parts)
from lmicontrol.models.manipulator import ManipulatorParameters, TwoLinkManipulator  # noqa: E402
from lmicontrol.weights import weight_from_spec  # noqa: E402

CONFIG = Path(__file__).resolve().parents[1] / "config" / "config.yaml"

#: (key, measurement, W2 on, cover, exact coordinates, description)
READINGS = [
    ("e", ("e",), "u", "corners", None, "e (the pipeline before issue 10)"),
    ("e+q_dot", ("e", "q_dot"), "u", "corners", None, "[e; q_dot] (adopted: manip_lpv)"),
    ("e+q", ("e", "q"), "u", "corners", None, "[e; q]"),
    ("r+q", ("r", "q"), "u", "corners", None, "[r; q]"),
    ("e+u_tilde", ("e", "u_tilde"), "u", "corners", None, "[e; u_tilde]"),
    ("e/W2_u_tilde", ("e",), "u_tilde", "corners", None, "e, W2 on u_tilde"),
    ("exact_tangent", ("e", "q_dot"), "u", "exact", "tangent", "[e; q_dot], exact cover (1/det H, tau, p2, p3) "
                                                                "(adopted: manip_lpv_exact)"),
    ("exact_p1", ("e", "q_dot"), "u", "exact", "p1", "[e; q_dot], exact cover (1/det H, p1, p2, p3)"),
    ("exact_p1/det", ("e", "q_dot"), "u", "exact", "p1/det", "[e; q_dot], box over (1/det H, p1/det H, p2, p3)"),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rs-bound", type=float, default=None,
                    help="trace R + trace S bound (default: designs/manip_lpv/synthesis/rs_bound)")
    ap.add_argument("--n-verify", type=int, default=0, help="random frozen points in the kernel's check")
    ap.add_argument("--only", default=None, help="comma-separated reading keys")
    args = ap.parse_args(argv)
    config = load_config(CONFIG)
    design = config["designs"]["manip_lpv"]
    lpv = config["manipulator"]["lpv"]
    robot = TwoLinkManipulator(ManipulatorParameters.from_config(config["manipulator"]["parameters"]))
    W = {k: weight_from_spec(v, k) for k, v in design["weights"].items()}
    bounds = [tuple(lpv["parameter_bounds"][k]) for k in ("p1", "p2", "p3")]
    synthesis = dict(design.get("synthesis", {}), n_verify=args.n_verify)
    if args.rs_bound is not None:
        synthesis["rs_bound"] = args.rs_bound
    keys = None if args.only is None else set(args.only.split(","))
    print(f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}; "
          f"polytopic_hinf options {synthesis}, seed {config['numerics']['random_seed']}\n")
    print("| reading (y, W2) | vertices | plant states | gamma_lmi | gamma (verified) | order | controller inputs | "
          "K poles (min, max real part) | time (s) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for key, meas, w2, cover, coords, text in READINGS:
        if keys is not None and key not in keys:
            continue
        t0 = time.perf_counter()
        try:
            options = ManipLpvOptions(measurement=meas, control_weight_on=w2, cover=cover,
                                      exact_coordinates=coords or "tangent", synthesis=synthesis, frozen_points=0,
                                      seed=int(config["numerics"]["random_seed"]))
            problem = manip_lpv_problem_from_parts(robot, lpv["prefilter_time_constant"], bounds, W["W1"], W["W2"],
                                                   options, key)
            d = manip_lpv_design(problem, quadstab=False)
        except Exception as exc:                     # report the failure, keep benchmarking
            # a VerificationError names the levels it tried: the first is gamma_lmi (1 + gamma_rtol)
            level = re.search(r"gamma = ([0-9.eE+-]+):", str(exc))
            lmi = (f"{float(level.group(1)) / (1 + synthesis.get('gamma_rtol', 1e-3)):.5g} (from the first "
                   "verification level)") if level else ""
            print(f"| {text} | | | {lmi} | failed: {type(exc).__name__}: {str(exc)[:150]} | | | | "
                  f"{time.perf_counter() - t0:.0f} |", flush=True)
            continue
        r = d.result
        import numpy as np
        poles = np.concatenate([np.linalg.eigvals(K.A).real for K in r.vertex_controllers]) if r.order else [0.0]
        print(f"| {text} | {problem.plant.n_vertices} | {problem.system.n_states} | {r.gamma_lmi:.5g} | "
              f"{r.gamma:.5g} | {r.order} | {problem.nmeas} | {min(poles):.2g}, {max(poles):.2g} | "
              f"{time.perf_counter() - t0:.0f} |", flush=True)


if __name__ == "__main__":
    main()
