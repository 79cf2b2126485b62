"""Benchmark of the LFT gain-scheduled H-infinity synthesis (not a timed test).

Runs the complete synthesis (bisection, reconstruction, frozen-parameter
verification at the corners and 200 random Theta) on the case studies and
prints a Markdown table; the numbers recorded in ``benchmarks/lft_results.md``
come from this script::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 \\
        .venv/bin/python benchmarks/bench_lft.py [--repeat 3]

Target (issue): one synthesis, bisection included, under 30 s.
"""
from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

from lmicontrol.cases import missile as missile_case, rtac as rtac_case
from lmicontrol.config import load_config
from lmicontrol.synthesis.lft_gain_scheduling import lft_gain_scheduled_hinf
from lmicontrol.synthesis.lft_gain_scheduling import LFTSynthesisOptions


def lft_options(n_random=200, seed=0, **fields):
    """LFTSynthesisOptions with ``n_random`` random frozen points and ``seed`` in the verification."""
    return LFTSynthesisOptions(**fields).with_verify(n_points=n_random, seed=seed)


CONFIG = load_config(Path(__file__).resolve().parents[1] / "config" / "config.yaml")


def _cases():
    missile = missile_case.lft_plant(CONFIG)
    yield "missile (ch. 7)", missile, dict(missile.info["recommended_options"])
    rtac = rtac_case.lft_plant(CONFIG, noise="both")
    yield "RTAC (6.4)", rtac, dict(rtac.info.get("recommended_options", {}))   # = config rtac_gs
    yield "RTAC (6.4)", rtac, {"scaling_form": "unit"}
    yield "RTAC (6.4)", rtac, {"scaling_form": "thesis"}
    yield "RTAC (6.4)", rtac, {"scaling_form": "thesis", "frequency_scale": 10.0}
    yield "RTAC (6.4), noise on theta", rtac_case.lft_plant(CONFIG, noise="theta"), \
        dict(rtac.info.get("recommended_options", {}))


def main(repeat: int = 1):
    rows = []
    for name, dp, options in _cases():
        times, res, err = [], None, None
        for _ in range(repeat):
            t0 = time.perf_counter()
            try:
                res = lft_gain_scheduled_hinf(dp.plant, dp.block_sizes, dp.nmeas, dp.ncon, options=lft_options(seed=20021, **options))
            except Exception as exc:            # report, do not hide
                err = f"{type(exc).__name__}: {str(exc)[:160]}"
                times.append(time.perf_counter() - t0)
                break
            times.append(time.perf_counter() - t0)
        if res is None:
            rows.append(f"| {name} | {options} | - | - | - | - | - | {min(times):.2f} | {err} |")
            continue
        i = res.info
        rows.append(
            f"| {name} | {options} | {res.gamma_lmi:.4f} | {res.gamma:.4f} | {res.order} | "
            f"{res.frozen_worst_norm:.4f} | {res.frozen_points} | "
            f"{np.median(times):.2f} (LMI {i['time_lmi']:.2f}, rec. {i['time_reconstruction']:.2f}, "
            f"verif. {i['time_verification']:.2f}) | ok |")
    print(f"python {platform.python_version()}, {platform.machine()}, repeat={repeat}\n")
    print("| case | options | gamma_lmi | gamma | order | frozen worst | frozen points | time [s] | status |")
    print("|---|---|---|---|---|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=1)
    main(ap.parse_args().repeat)
