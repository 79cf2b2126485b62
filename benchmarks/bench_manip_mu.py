"""mu-synthesis of the manipulator, thesis section 5.4.2 (D-K iteration on the plant of Figure 5.12).

Not a test: runs the whole design and prints a Markdown report (also written to
``benchmarks/mu_design_results.md``)::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_manip_mu.py

Reported: per-iteration K-step gamma, mu peaks, orders and timings; the final
robust-stability / robust-performance mu peaks for the thesis structure
(delta1, delta2 as non-repeated complex 2x2 blocks) and for the true repeated
structure; the worst-case gain at alpha = 0.78; and the per-q2 analysis of
Figures 5.17-5.18 (only the 2x2 complex Delta, delta closed at cos q2, sin q2).
Thesis numbers (section 5.4.2) are printed next to ours for comparison; no
weight or tolerance is tuned toward them.
"""
from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

from lmicontrol.config import load_config
from lmicontrol.cases import manipulator_mu as cs
from lmicontrol.analysis.mu import worst_case_gain

ROOT = Path(__file__).resolve().parents[1]

# thesis section 5.4.2 (text next to Figures 5.13-5.18)
THESIS = dict(order=36, rs_peak=1.28, rs_freq=4.94, rp_peak=1.45, rp_freq=0.17, wc_alpha=0.78,
              wc_gain=4.79, wc_freq=4.88, q2_worst_deg=30.0, q2_perf=1.51, q2_stab=0.30)


def _fmt(x, p=4):
    return "—" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{p}g}"


def report(design, extra, lines):
    dk = design["dk"]
    out = lines
    out.append(f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}; "
               "OpenBLAS/OMP 1 thread.\n")
    out.append("## D-K iteration (thesis structure: 3 full complex 2x2 blocks + 2x4 performance block)\n")
    out.append(f"Plant: Wu {extra.get('uncertainty_weight')}; D-scale data clip {extra.get('dscale_range')}.\n")
    out.append(f"Grid: {design['omega'].size} points, {design['omega'][0]:.3g}–{design['omega'][-1]:.3g} rad/s; "
               f"D order {extra['d_order']}; termination: {dk.termination}; best iteration {dk.best_iteration}.\n")
    out.append("| it | plant states | K order | D orders | γ (K-step, certified) | verified ‖·‖∞ | "
               "μ peak upper | μ peak lower | at ω (rad/s) | K-step (s) | iteration (s) | solver failed / steps |")
    out.append("|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for h in dk.history:
        hi = h.hinf_info
        out.append(f"| {h.iteration} | {h.plant_order} | {h.controller_order} | {h.d_orders} | {h.gamma:.4g} | "
                   f"{_fmt(hi.get('verified_norm'))} | {h.mu_peak_upper:.4f} | {h.mu_peak_lower:.4f} | "
                   f"{h.mu_peak_frequency:.3g} | {_fmt(hi.get('time_total'), 3)} | {h.time:.1f} | "
                   f"{hi.get('n_solver_failed', '—')}/{hi.get('n_solver_steps', '—')} |")
    out.append("")
    rs_t, rp_t, rs_r, rp_r = design["rs_thesis"], design["rp_thesis"], design["rs_true"], design["rp_true"]
    out.append("## Final controller\n")
    out.append(f"Controller order {design['controller'].nstates} (thesis {THESIS['order']}).\n")
    out.append("| quantity | this design | at ω (rad/s) | thesis | at ω (rad/s) |")
    out.append("|---|---:|---:|---:|---:|")
    out.append(f"| μ_RS upper, thesis structure | {rs_t.peak_upper:.4f} | {rs_t.peak_frequency:.3g} | "
               f"{THESIS['rs_peak']} | {THESIS['rs_freq']} |")
    out.append(f"| μ_RS lower (complex), thesis structure | {rs_t.peak_lower:.4f} | "
               f"{rs_t.peak_lower_frequency:.3g} | | |")
    out.append(f"| μ_RP upper, thesis structure | {rp_t.peak_upper:.4f} | {rp_t.peak_frequency:.3g} | "
               f"{THESIS['rp_peak']} | {THESIS['rp_freq']} |")
    out.append(f"| μ_RP lower (complex), thesis structure | {rp_t.peak_lower:.4f} | "
               f"{rp_t.peak_lower_frequency:.3g} | | |")
    if rs_r is not None:
        out.append(f"| μ_RS upper, true repeated structure | {rs_r.peak_upper:.4f} | {rs_r.peak_frequency:.3g} | | |")
        out.append(f"| μ_RP upper, true repeated structure | {rp_r.peak_upper:.4f} | {rp_r.peak_frequency:.3g} | | |")
    wc = extra.get("wc")
    if wc is not None:
        out.append(f"| worst-case gain α = {THESIS['wc_alpha']} (upper bound) | {_fmt(wc.upper)} | | "
                   f"{THESIS['wc_gain']} | {THESIS['wc_freq']} |")
        out.append(f"| worst-case gain α = {THESIS['wc_alpha']} (achieved by Δ_bad) | {_fmt(wc.lower)} | "
                   f"{_fmt(wc.frequency, 3)} | | |")
    out.append("")
    rows = extra.get("q2_rows")
    if rows:
        out.append("## Per-q2 analysis (Figures 5.17–5.18): only the 2x2 complex Δ, δ = (cos q2, sin q2)\n")
        out.append(f"Thesis: worst at q2 = {THESIS['q2_worst_deg']}°, performance bound {THESIS['q2_perf']}, "
                   f"stability bound {THESIS['q2_stab']}.\n")
        hdr = "| q2 (deg) | nominally stable | μ_RS = σ̄ peak | at ω | μ_RP peak | at ω |"
        sep = "|---:|---|---:|---:|---:|---:|"
        if any("wc" in r for r in rows):
            hdr += " worst-case gain α = 1 (upper / achieved) |"
            sep += "---:|"
        out.append(hdr)
        out.append(sep)
        for r in rows:
            line = (f"| {np.rad2deg(r['q2']):.0f} | {r['stable']} | {r['rs_peak']:.4f} | {r['rs_frequency']:.3g} | "
                    f"{r['rp_peak']:.4f} | {r['rp_frequency']:.3g} |")
            if "wc" in r:
                line += f" {_fmt(r['wc'].upper)} / {_fmt(r['wc'].lower)} |"
            out.append(line)
        out.append("")
    out.append("## Timings (s)\n")
    out.append("| step | time |")
    out.append("|---|---:|")
    for k, v in {**design["timings"], **extra["timings"]}.items():
        out.append(f"| {k} | {v:.1f} |")
    out.append("")
    return out


def kstep_reproducer(cfg, d_order, omega, uncertainty_weight="after_delta", dscale_range=None):
    """Reproducer of the failing K-step: iteration-2 scaled plant of the D-K iteration.

    The plain H-infinity controller ``K1`` of iteration 1 is a feasible (lower-order)
    controller for the scaled plant ``D_L P D_R^-1``, so the LMIs of ``hinfsyn_lmi`` must be
    feasible for every gamma above ``||D_L F_l(P, K1) D_R^-1||_inf``; a failure there is numerical.
    """
    from lmicontrol.analysis.mu import mu_frequency_response
    from lmicontrol.analysis.norms import hinf_norm
    from lmicontrol.analysis.verify import closed_loop
    from lmicontrol.errors import SynthesisError
    from lmicontrol.synthesis.dk_iteration import fit_dscale, scale_plant
    from lmicontrol.synthesis.hinf_lmi import hinfsyn_lmi
    _, _, P, info = cs.manip_mu_problem(cfg, uncertainty_weight)
    blocks = info["rp_thesis"]
    K1 = hinfsyn_lmi(P, 2, 2).controller
    mu = mu_frequency_response(closed_loop(P, K1, 2, 2), omega, blocks)
    dmag = mu.dscale_magnitudes()
    dmag_fit = dmag if dscale_range is None else np.clip(dmag, *dscale_range)
    fits = [fit_dscale(omega, dmag_fit[:, i], d_order, weight=mu.upper) for i in range(3)] + [None]
    Ps = scale_plant(P, blocks, fits, 2, 2)
    achieved = float(hinf_norm(closed_loop(Ps, K1, 2, 2))[0])
    roots = [np.concatenate([np.roots(f.tf.num[0][0]), np.roots(f.tf.den[0][0])]) for f in fits[:3]]
    t0 = time.perf_counter()
    try:
        res = hinfsyn_lmi(Ps, 2, 2)
        steps = res.info["solver_steps"]
        failed = sum(1 for st in steps if st.get("status") == "solver failed")
        outcome = (f"returned: certified gamma = {res.gamma:.4g}, verified norm {res.verified_norm:.4g}; "
                   f"{failed} of {len(steps)} solver steps 'solver failed': "
                   + ", ".join(f"{st['step']}: {st['status']}" for st in steps))
    except SynthesisError as exc:
        outcome = f"{type(exc).__name__}: {exc}"
    return {"d_order": d_order, "states": Ps.nstates, "uncertainty_weight": uncertainty_weight,
            "dscale_range": dscale_range, "K1_scaled_norm": achieved, "outcome": outcome,
            "time": time.perf_counter() - t0,
            "root_range": (float(min(np.abs(r).min() for r in roots)), float(max(np.abs(r).max() for r in roots))),
            "dmag_range": (float(np.nanmin(dmag[:, :3])), float(np.nanmax(dmag[:, :3])))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-iter", type=int, default=4)
    ap.add_argument("--d-orders", type=int, nargs="*", default=[1],
                    help="D-scale orders to run (2 gives the thesis's 36-state controller)")
    ap.add_argument("--no-true-structure", action="store_true")
    ap.add_argument("--uncertainty-weight", default="before_delta", choices=["before_delta", "after_delta"])
    ap.add_argument("--dscale-range", type=float, nargs=2, default=[1e-2, 1e2],
                    help="clip of the D-scale data before the fit")
    ap.add_argument("--no-clip", action="store_true", help="plain dk_iteration (no D-scale clip)")
    ap.add_argument("--no-worst-case", action="store_true")
    ap.add_argument("--reproducer", type=int, nargs="*", default=[],
                    help="D orders for which the iteration-2 K-step is rerun standalone")
    ap.add_argument("--reproducer-clip", action="store_true",
                    help="reproducer with the plant/clip options above instead of after_delta, no clip")
    ap.add_argument("--output", default=str(ROOT / "benchmarks" / "mu_design_results.md"))
    args = ap.parse_args(argv)
    t_all = time.perf_counter()
    cfg = load_config(str(ROOT / "config" / "config.yaml"))
    lines = ["# μ-synthesis of the manipulator (thesis 5.4.2): `benchmarks/bench_manip_mu.py`\n",
             f"Command: `bench_manip_mu.py {' '.join(argv if argv is not None else sys.argv[1:])}`\n"]
    for d_order in args.d_orders:
        t0 = time.perf_counter()
        design = cs.manip_mu_design(cfg, d_order=d_order, max_iter=args.max_iter,
                                    true_structure=not args.no_true_structure,
                                    uncertainty_weight=args.uncertainty_weight,
                                    dscale_range=None if args.no_clip else tuple(args.dscale_range))
        extra = {"d_order": d_order, "timings": {}, "uncertainty_weight": args.uncertainty_weight,
                 "dscale_range": None if args.no_clip else tuple(args.dscale_range)}
        omega = design["omega"]
        info = design["info"]
        if not args.no_worst_case:
            t1 = time.perf_counter()
            try:
                extra["wc"] = worst_case_gain(design["closed_loop"], info["uncertainty_thesis"],
                                              THESIS["wc_alpha"], omega)
            except Exception as exc:  # report, do not hide
                print(f"worst-case gain failed: {type(exc).__name__}: {exc}", file=sys.stderr)
            extra["timings"]["worst_case_gain"] = time.perf_counter() - t1
        t1 = time.perf_counter()
        q2_deg = np.arange(0.0, 360.0, 30.0)
        extra["q2_rows"] = cs.manip_mu_fixed_q2_analysis(design["closed_loop"], np.deg2rad(q2_deg), omega,
                                                         worst_case=not args.no_worst_case)
        extra["timings"]["per_q2_analysis"] = time.perf_counter() - t1
        extra["timings"]["design_and_analysis_total"] = time.perf_counter() - t0
        lines.append(f"# D-scale order {d_order} (full-order controller of the scaled plant: "
                     f"{12 + 12 * d_order} states)\n")
        report(design, extra, lines)
        print(f"d_order {d_order} done in {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
        Path(args.output).write_text("\n".join(lines) + "\n")      # partial results survive a later failure
    for d_order in args.reproducer:
        if args.reproducer_clip:
            rep = kstep_reproducer(cfg, d_order, cs.MANIP_MU_OMEGA, args.uncertainty_weight,
                                   None if args.no_clip else tuple(args.dscale_range))
        else:
            rep = kstep_reproducer(cfg, d_order, cs.MANIP_MU_OMEGA)
        lines.append(f"# Reproducer: iteration-2 K-step, D order {d_order} ({rep['states']} states), "
                     f"Wu {rep['uncertainty_weight']}, D data clip {rep['dscale_range']}\n")
        lines.append(f"- D-scale data range {rep['dmag_range'][0]:.3g} … {rep['dmag_range'][1]:.3g}; fitted "
                     f"pole/zero magnitudes {rep['root_range'][0]:.3g} … {rep['root_range'][1]:.3g} rad/s")
        lines.append(f"- iteration-1 controller on the scaled plant: ‖D_L F_l(P, K1) D_R⁻¹‖∞ = "
                     f"{rep['K1_scaled_norm']:.4g} (so the LMIs are feasible above this level)")
        lines.append(f"- `hinfsyn_lmi(Ps, 2, 2)` after {rep['time']:.1f} s: {rep['outcome']}\n")
    lines.append(f"Total benchmark time: {time.perf_counter() - t_all:.1f} s\n")
    text = "\n".join(lines)
    print(text)
    Path(args.output).write_text(text + "\n")


if __name__ == "__main__":
    main()
