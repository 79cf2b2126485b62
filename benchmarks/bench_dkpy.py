"""dkpy 0.1.9 (PyPI ``dkpy``, the other Python D-K iteration) on the manipulator mu problem of 5.4.2.

Not a test.  dkpy is installed in a *separate* virtual environment (never in the project's)::

    python3 -m venv /work/venv-dkpy && /work/venv-dkpy/bin/pip install dkpy==0.1.9
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_dkpy.py [--python /work/venv-dkpy/bin/python]

The driver (project venv) builds the plant of Figure 5.12 (Wu before Delta) and hands it to a
worker process in the dkpy venv (``--worker``), which runs ``dkpy.DkIterFixedOrder`` with the
same block structure as our design (three complex full 2x2 blocks + the 2x4 performance block),
the same 61-point grid and D order 2, once with dkpy's Riccati K-step (``HinfSynSlicot`` =
``control.hinfsyn``, SLICOT SB10AD) and once with its LMI K-step (``HinfSynLmiBisection``), mu by
``SsvLmiBisection`` (one job: single core) and D fits by ``DScaleFitSlicot``.  Every iterate's
controller is written as it appears (a hook on dkpy's per-iteration fit-order call), so a run that
hangs or crashes still leaves its earlier iterates; each run is killed after ``--timeout`` seconds.
The driver then analyses every dkpy controller (in its Gramian-balanced realization: dkpy's
SB10AD controllers have entries up to ~1e9) with *our* mu code (thesis structure, same grid)
and the q2 = 0..359 deg nominal-stability sweep, and writes a section into
``benchmarks/mu_design_results.md`` (replacing an earlier dkpy section).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
MARKER = "<!-- bench_dkpy.py section -->"


# ----------------------------------------------------------------------------- worker (dkpy venv)
def worker(plant_file, out_file, kstep, iterations, order, ssv_solver):
    import control
    import dkpy

    data = np.load(plant_file)
    P = control.ss(data["A"], data["B"], data["C"], data["D"])
    omega = data["omega"]
    blocks = [dkpy.ComplexFullBlock(2, 2), dkpy.ComplexFullBlock(2, 2), dkpy.ComplexFullBlock(2, 2),
              dkpy.ComplexFullBlock(2, 4)]
    t0 = time.perf_counter()
    out = open(out_file, "a")

    def emit(**rec):
        rec["time"] = time.perf_counter() - t0
        out.write(json.dumps(rec) + "\n")
        out.flush()

    class Logged(dkpy.DkIterFixedOrder):
        def _get_fit_order(self, iteration, omega, mu_omega, D_l_omega, D_r_omega, P, K, block_structure):
            emit(event="iterate", iteration=int(iteration) + 1, mu_peak=float(np.max(mu_omega)),
                 n_nan=int(np.sum(~np.isfinite(mu_omega))),
                 K=None if K is None else [np.asarray(M).tolist() for M in (K.A, K.B, K.C, K.D)])
            return super()._get_fit_order(iteration, omega, mu_omega, D_l_omega, D_r_omega, P, K, block_structure)

    synth = dkpy.HinfSynSlicot() if kstep == "slicot" else dkpy.HinfSynLmiBisection()
    ssv = dkpy.SsvLmiBisection(n_jobs=1) if ssv_solver == "default" else \
        dkpy.SsvLmiBisection(n_jobs=1, solver_params={"solver": ssv_solver})
    dk = Logged(controller_synthesis=synth, structured_singular_value=ssv,
                d_scale_fit=dkpy.DScaleFitSlicot(), n_iterations=iterations, fit_order=order)
    emit(event="start", kstep=kstep, dkpy_version=getattr(dkpy, "__version__", "0.1.9"))
    try:
        K, N, mu, _, _ = dk.synthesize(P, 2, 2, omega, blocks)
        emit(event="done", mu_peak=None if mu is None else float(mu),
             order=None if K is None else int(K.nstates))
    except BaseException as exc:  # noqa: BLE001 - recorded (Clarabel's Rust panics are BaseExceptions)
        emit(event="error", error=f"{type(exc).__name__}: {str(exc)[:300]}")


# ----------------------------------------------------------------------------- driver (project venv)
def run_variant(python, plant_file, kstep, iterations, order, timeout, tmp, ssv_solver="default"):
    out_file = Path(tmp) / f"dkpy_{kstep}_{ssv_solver}.jsonl"
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    env.pop("PYTHONPATH", None)
    t0 = time.perf_counter()
    status = "finished"
    err_file = Path(tmp) / f"dkpy_{kstep}_{ssv_solver}.stderr"
    try:
        with open(err_file, "w") as err:
            proc = subprocess.run([python, __file__, "--worker", str(plant_file), str(out_file), "--kstep", kstep,
                                   "--iterations", str(iterations), "--order", str(order),
                                   "--ssv-solver", ssv_solver],
                                  env=env, timeout=timeout, check=False, stdout=subprocess.DEVNULL, stderr=err)
        if proc.returncode != 0:
            status = f"worker exited with code {proc.returncode}"
    except subprocess.TimeoutExpired:
        status = f"killed after {timeout:g} s"
    wall = time.perf_counter() - t0
    recs = [json.loads(line) for line in out_file.read_text().splitlines()] if out_file.exists() else []
    if not any(r.get("event") in ("done", "error") for r in recs) and err_file.exists():
        tail = [ln for ln in err_file.read_text().splitlines() if ln.strip()][-3:]
        status += ("; stderr: " + " / ".join(t.strip()[:200] for t in tail)) if tail else ""
    return status, wall, recs


def analyse(cfg, recs):
    import control
    from lmicontrol.cases import manipulator_mu as cs
    from lmicontrol.analysis.mu import robust_stability_performance
    from lmicontrol.analysis.verify import balance_realization, closed_loop, closed_loop_stability
    _, _, P, info = cs.manip_mu_problem(cfg, "before_delta")
    omega = cs.manip_mu_omega(cfg)
    rows = []
    for r in recs:
        if r.get("event") != "iterate" or r.get("K") is None:
            continue
        K = balance_realization(control.ss(*[np.asarray(M, float) for M in r["K"]]), "gramian")
        stable, alpha = closed_loop_stability(P, K, 2, 2)
        row = dict(iteration=r["iteration"], order=int(K.nstates), dkpy_mu=r["mu_peak"], n_nan=r["n_nan"],
                   time=r["time"], stable=stable)
        if stable:
            N = closed_loop(P, K, 2, 2)
            rs, rp = robust_stability_performance(N, omega, info["uncertainty_thesis"], 2, 4)
            ab = [closed_loop_stability(cs.fixed_q2_closed_loop(P, np.deg2rad(q)), K, 2, 2)[1]
                  for q in np.arange(0.0, 360.0, 1.0)]
            row.update(rp=rp.peak_upper, rp_w=rp.peak_frequency, rs=rs.peak_upper, rs_w=rs.peak_frequency,
                       q2_stable=bool(np.max(ab) < 0))
        rows.append(row)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worker", nargs=2, metavar=("PLANT_NPZ", "OUT_JSONL"))
    ap.add_argument("--kstep", default="slicot", choices=["slicot", "lmi"])
    ap.add_argument("--iterations", type=int, default=15)
    ap.add_argument("--order", type=int, default=2)
    ap.add_argument("--python", default="/work/venv-dkpy/bin/python", help="interpreter of the dkpy venv")
    ap.add_argument("--timeout", type=float, default=300.0, help="cap (s) of each dkpy run")
    ap.add_argument("--variants", nargs="*", default=["slicot:default", "lmi:default", "slicot:SCS"],
                    help="K-step:mu-solver pairs (K-step slicot|lmi; cvxpy solver of SsvLmiBisection or 'default')")
    ap.add_argument("--ssv-solver", default="default", help=argparse.SUPPRESS)
    ap.add_argument("--output", default=str(ROOT / "benchmarks" / "mu_design_results.md"))
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.worker[0], args.worker[1], args.kstep, args.iterations, args.order, args.ssv_solver)
        return
    import control
    from lmicontrol.config import load_config
    from lmicontrol.cases import manipulator_mu as cs
    cfg = load_config(str(ROOT / "config" / "config.yaml"))
    _, _, P, _ = cs.manip_mu_problem(cfg, "before_delta")
    omega = cs.manip_mu_omega(cfg)
    lines = [MARKER, "", "## dkpy 0.1.9 on the same plant and block structure (`benchmarks/bench_dkpy.py`)", "",
             f"`dkpy.DkIterFixedOrder`, {args.iterations} iterations, D order {args.order}, grid {omega.size} points "
             f"{omega[0]:.3g}–{omega[-1]:.3g} rad/s, `SsvLmiBisection(n_jobs=1)`, `DScaleFitSlicot`; each run "
             f"capped at {args.timeout:g} s.  μ_RP / μ_RS / q2 columns: every dkpy iterate re-analysed with this "
             "project's μ code (thesis structure, same grid); 'dkpy μ' is dkpy's own value.", ""]
    with tempfile.TemporaryDirectory() as tmp:
        plant_file = Path(tmp) / "plant.npz"
        A, B, C, D = control.ssdata(P)
        np.savez(plant_file, A=A, B=B, C=C, D=D, omega=omega)
        for variant in args.variants:
            kstep, ssv_solver = (variant.split(":") + ["default"])[:2]
            status, wall, recs = run_variant(args.python, plant_file, kstep, args.iterations, args.order,
                                             args.timeout, tmp, ssv_solver)
            name = {"slicot": "HinfSynSlicot (control.hinfsyn, SB10AD)", "lmi": "HinfSynLmiBisection"}[kstep]
            name += f", μ solver {ssv_solver}"
            events = [r for r in recs if r.get("event") in ("error", "done")]
            end = (events[-1].get("error") or f"done, returned μ {events[-1].get('mu_peak')}") if events else status
            lines.append(f"### K-step {name}: {status}, wall {wall:.0f} s; outcome: {end}\n")
            rows = analyse(cfg, recs)
            lines.append("| iteration | K order | time since start (s) | dkpy μ peak (NaN freqs) | stable | μ_RP (at ω) | "
                         "μ_RS (at ω) | stable q2 = 0…359° |")
            lines.append("|---:|---:|---:|---:|---|---:|---:|---|")
            for r in rows:
                rp = f"{r['rp']:.4f} ({r['rp_w']:.3g})" if "rp" in r else "—"
                rs = f"{r['rs']:.4f} ({r['rs_w']:.3g})" if "rs" in r else "—"
                lines.append(f"| {r['iteration']} | {r['order']} | {r['time']:.1f} | {r['dkpy_mu']:.4f} ({r['n_nan']}) | "
                             f"{r['stable']} | {rp} | {rs} | {r.get('q2_stable', '—')} |")
            if not rows:
                lines.append("| — | | | no iterate completed | | | | |")
            lines.append("")
            print(f"dkpy {variant}: {status}, {len(rows)} iterates", file=sys.stderr, flush=True)
    text = "\n".join(lines) + "\n"
    out = Path(args.output)
    old = out.read_text() if out.exists() else ""
    out.write_text((old.split(MARKER)[0].rstrip() + "\n\n" if old else "") + text)
    print(text)


if __name__ == "__main__":
    main()
