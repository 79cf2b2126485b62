"""mu-synthesis of the manipulator, thesis section 5.4.2 (D-K iteration on the plant of Figure 5.12).

Not a test: runs the design of ``designs/manip_mu/dk`` (config/config.yaml) with every analysis the
figures need and prints a Markdown report (written to ``benchmarks/mu_design_results.md`` unless
``--output`` says otherwise)::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_manip_mu.py
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_manip_mu.py --sweep

``--sweep`` runs the D-K alone for the parameter sweep (D-data clip range, D order, D-fit
sections, iteration count) and reports the best mu_RP, mu_RS and the q2 stability of each.

Reported for the design: per-iteration K-step gamma, mu peak, K-step method and timings; the
robust-stability / robust-performance mu peaks for the thesis structure (delta1, delta2 as
non-repeated complex 2x2 blocks) and for the true repeated structure; nominal stability for
q2 = 0..359 deg; the per-q2 analysis of Figures 5.17-5.18; the worst-case gain at alpha = 0.78;
the Hankel singular values of the controller.  Thesis numbers (section 5.4.2) are printed next
to ours; no weight or tolerance is tuned toward them.
"""
from __future__ import annotations

import argparse
import platform
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from lmicontrol.config import load_config
from lmicontrol.cases import manipulator_mu as cs
from lmicontrol.analysis.mu import worst_case_gain
from lmicontrol.analysis.reduction import reduce_controller
from lmicontrol.analysis.verify import closed_loop_stability
from lmicontrol.synthesis.dk_iteration import DFitOptions, DKOptions

ROOT = Path(__file__).resolve().parents[1]

# thesis section 5.4.2 (text next to Figures 5.13-5.18)
THESIS = dict(order=36, rs_peak=1.28, rs_freq=4.94, rp_peak=1.45, rp_freq=0.17, wc_alpha=0.78,
              wc_gain=4.79, wc_freq=4.88, q2_worst_deg=30.0, q2_perf=1.51, q2_stab=0.30)


def _fmt(x, p=4):
    return "—" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{p}g}"


def q2_stability(plant, controller, q2_deg):
    """Spectral abscissa of the nominal loop at each q2: the delta channels of the *plant* closed at
    (cos q2, sin q2), then the loop with the Gramian-balanced controller (closed_loop_stability)."""
    return np.array([closed_loop_stability(cs.fixed_q2_closed_loop(plant, np.deg2rad(q)), controller, 2, 2)[1]
                     for q in q2_deg])


def sweep(cfg, args, lines):
    base = DKOptions.from_config(cfg["designs"]["manip_mu"]["dk"])
    omega = cs.manip_mu_omega(cfg)
    cases = []
    for clip in (1e2, 1e3, 1e4, None):
        cases.append((f"clip {'none' if clip is None else f'[1e-{int(np.log10(clip))}, 1e{int(np.log10(clip))}]'}",
                      replace(base, dscale_range=None if clip is None else (1 / clip, clip))))
    cases.append(("D order 1", replace(base, d_order=1)))
    cases.append(("sections real", replace(base, fit=DFitOptions(sections="real"))))
    cases.append(("sections quadratic", replace(base, fit=DFitOptions(sections="quadratic"))))
    for n in (10, 20, 25):
        cases.append((f"{n} iterations", replace(base, max_iter=n)))
    cases.append(("Wu after Δ", base))
    lines.append("## Parameter sweep (D-K only; everything else as in `designs/manip_mu/dk`)\n")
    lines.append(f"Base: D order {base.d_order}, {base.max_iter} iterations (best kept), clip {base.dscale_range}, "
                 f"D-fit sections {base.fit.sections}, K-step {base.kstep}.\n")
    lines.append("| case | K order | best it. | μ_RP peak per iteration | best μ_RP (at ω) | μ_RS (at ω) | "
                 "stable q2 = 0…359° | worst q2 abscissa | K-step methods | D-K time (s) |")
    lines.append("|---|---:|---:|---|---:|---:|---|---:|---|---:|")
    q2 = np.arange(0.0, 360.0, 1.0)
    for name, opt in cases:
        t0 = time.perf_counter()
        uw = "after_delta" if name == "Wu after Δ" else "before_delta"
        try:
            d = cs.manip_mu_design(cfg, options=opt, omega=omega, true_structure=False, uncertainty_weight=uw)
        except Exception as exc:  # report, do not hide
            lines.append(f"| {name} | — | — | {type(exc).__name__}: {exc} | | | | | | {time.perf_counter() - t0:.1f} |")
            continue
        dk = d["dk"]
        ab = q2_stability(d["plant"], d["controller"], q2)
        methods = sorted({h.kstep_method.split(" (")[0] for h in dk.history})
        peaks = ", ".join(f"{h.mu_peak_upper:.3f}" for h in dk.history)
        lines.append(f"| {name} | {d['controller'].nstates} | {dk.best_iteration} | {peaks} | "
                     f"{d['rp_thesis'].peak_upper:.4f} ({d['rp_thesis'].peak_frequency:.3g}) | "
                     f"{d['rs_thesis'].peak_upper:.4f} ({d['rs_thesis'].peak_frequency:.3g}) | "
                     f"{'yes' if np.all(ab < 0) else 'no: ' + str(int(np.sum(ab >= 0))) + ' unstable'} | "
                     f"{ab.max():.3g} | {', '.join(methods)} | {dk.info['time_total']:.1f} |")
        print(f"{name}: {d['rp_thesis'].peak_upper:.4f} in {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
        if dk.termination and not dk.termination.startswith("max_iter"):
            lines.append(f"|  | | | termination: {dk.termination[:200]} | | | | | | |")
    lines.append("")


def design_report(cfg, args, lines):
    t_all = time.perf_counter()
    design = cs.manip_mu_design(cfg, true_structure=True)
    dk, omega, info = design["dk"], design["omega"], design["info"]
    timings = dict(design["timings"])
    opt = dk.info["options"]
    # nominal stability for every q2 (1 deg steps)
    t1 = time.perf_counter()
    q2 = np.arange(0.0, 360.0, 1.0)
    ab = q2_stability(design["plant"], design["controller"], q2)
    timings["q2 stability sweep (360 points)"] = time.perf_counter() - t1
    # per-q2 mu (Figures 5.17-5.18) on a 30-degree grid
    t1 = time.perf_counter()
    q2_rows = cs.manip_mu_fixed_q2_analysis(design["closed_loop"], np.deg2rad(np.arange(0.0, 360.0, 30.0)), omega,
                                            worst_case=True)
    timings["per-q2 mu + worst case, 12 points"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    wc = worst_case_gain(design["closed_loop"], info["uncertainty_thesis"], THESIS["wc_alpha"], omega)
    timings[f"worst-case gain α = {THESIS['wc_alpha']}"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    red = reduce_controller(design["controller"], 15)
    timings["Hankel singular values"] = time.perf_counter() - t1
    timings["bench total"] = time.perf_counter() - t_all

    out = lines
    out.append("## D-K iteration (thesis structure: 3 full complex 2x2 blocks + 2x4 performance block)\n")
    out.append(f"Options (`designs/manip_mu/dk`): D order {opt.d_order}, {opt.max_iter} iterations "
               f"(rtol {opt.rtol}: fixed count, best kept), D data clipped to {opt.dscale_range}, D-fit sections "
               f"{opt.fit.sections} (ζ ≥ {opt.fit.zeta_min}, roots inside the grid), K-step {opt.kstep}, "
               f"time limit {opt.kstep_time_limit} s per K-step; grid {omega.size} points "
               f"{omega[0]:.3g}–{omega[-1]:.3g} rad/s; Wu before Δ.\n")
    out.append(f"Termination: {dk.termination}; best iteration {dk.best_iteration}.\n")
    out.append("| it | plant states | K order | γ (K-step) | verified ‖·‖∞ | γ hint | SB10FD calls (numerical failures) "
               "| μ_RP peak | at ω (rad/s) | K-step method | K-step (s) | iteration (s) |")
    out.append("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|")
    for h in dk.history:
        hi = h.hinf_info
        out.append(f"| {h.iteration} | {h.plant_order} | {h.controller_order} | {h.gamma:.5g} | "
                   f"{_fmt(hi.get('verified_norm'), 5)} | {_fmt(hi.get('gamma_hint'), 5)} | "
                   f"{hi.get('n_trials')} ({hi.get('n_numerical_failures')}) | {h.mu_peak_upper:.4f} | "
                   f"{h.mu_peak_frequency:.3g} | {h.kstep_method} | {h.kstep_time:.2f} | {h.time:.2f} |")
    out.append("")
    rs_t, rp_t, rs_r, rp_r = design["rs_thesis"], design["rp_thesis"], design["rs_true"], design["rp_true"]
    K = design["controller"]
    out.append("## Final controller\n")
    out.append(f"Controller order {K.nstates} (thesis {THESIS['order']}); largest |entry| of the balanced "
               f"realization {max(np.abs(np.asarray(M)).max() for M in (K.A, K.B, K.C)):.3g}; "
               f"poles: max Re {np.max(np.linalg.eigvals(K.A).real):.3g}, max |λ| "
               f"{np.max(np.abs(np.linalg.eigvals(K.A))):.3g}.\n")
    out.append("| quantity | this design | at ω (rad/s) | thesis | at ω (rad/s) |")
    out.append("|---|---:|---:|---:|---:|")
    out.append(f"| μ_RS upper, thesis structure | {rs_t.peak_upper:.4f} | {rs_t.peak_frequency:.3g} | "
               f"{THESIS['rs_peak']} | {THESIS['rs_freq']} |")
    out.append(f"| μ_RS lower (complex), thesis structure | {rs_t.peak_lower:.4f} | {rs_t.peak_lower_frequency:.3g} | | |")
    out.append(f"| μ_RP upper, thesis structure | {rp_t.peak_upper:.4f} | {rp_t.peak_frequency:.3g} | "
               f"{THESIS['rp_peak']} | {THESIS['rp_freq']} |")
    out.append(f"| μ_RP lower (complex), thesis structure | {rp_t.peak_lower:.4f} | {rp_t.peak_lower_frequency:.3g} | | |")
    out.append(f"| μ_RS upper, true repeated structure | {rs_r.peak_upper:.4f} | {rs_r.peak_frequency:.3g} | | |")
    out.append(f"| μ_RP upper, true repeated structure | {rp_r.peak_upper:.4f} | {rp_r.peak_frequency:.3g} | | |")
    out.append(f"| worst-case gain α = {THESIS['wc_alpha']} (upper bound) | {_fmt(wc.upper)} | | "
               f"{THESIS['wc_gain']} | {THESIS['wc_freq']} |")
    out.append(f"| worst-case gain α = {THESIS['wc_alpha']} (achieved by Δ_bad) | {_fmt(wc.lower)} | "
               f"{_fmt(wc.frequency, 3)} | | |")
    out.append(f"| nominally stable for q2 = 0…359° (1° steps) | {'yes' if np.all(ab < 0) else 'NO'} | "
               f"max spectral abscissa {ab.max():.3g} at {q2[int(np.argmax(ab))]:.0f}° | yes | |")
    out.append("")
    hsv = red.hankel_singular_values
    out.append(f"Hankel singular values of the controller (α-stable part, {hsv.size} of {K.nstates} states; "
               f"{red.n_unstable} modes with Re λ ≥ α = {red.alpha:.3g} kept exactly by the reduction):\n")
    out.append("    " + ", ".join(f"{v:.4g}" for v in hsv) + "\n")
    out.append(f"A-priori bound 2 Σ(discarded) for 15 states: {red.error_bound:.4g} (achieved ‖K − K_15‖∞ "
               f"{red.error_hinf:.4g}; the reduction itself is the lead's, this is only the HSV report).\n")
    out.append("## Per-q2 analysis (Figures 5.17–5.18): only the 2x2 complex Δ, δ = (cos q2, sin q2)\n")
    out.append(f"Thesis: worst at q2 = {THESIS['q2_worst_deg']}°, performance bound {THESIS['q2_perf']}, "
               f"stability bound {THESIS['q2_stab']}.\n")
    out.append("| q2 (deg) | nominally stable | μ_RS = σ̄ peak | at ω | μ_RP peak | at ω | worst-case gain α = 1 (upper / achieved) |")
    out.append("|---:|---|---:|---:|---:|---:|---:|")
    for r in q2_rows:
        wcr = r.get("wc")
        out.append(f"| {np.rad2deg(r['q2']):.0f} | {r['stable']} | {r['rs_peak']:.4f} | {r['rs_frequency']:.3g} | "
                   f"{r['rp_peak']:.4f} | {r['rp_frequency']:.3g} | "
                   f"{'—' if wcr is None else _fmt(wcr.upper) + ' / ' + _fmt(wcr.lower)} |")
    out.append("")
    out.append("## Timings (s)\n")
    out.append("| step | time |")
    out.append("|---|---:|")
    for k, v in timings.items():
        out.append(f"| {k} | {v:.1f} |")
    out.append("")
    return design


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", action="store_true", help="parameter sweep of the D-K (clip, D order, sections, iterations)")
    ap.add_argument("--no-design", action="store_true", help="skip the full design report")
    ap.add_argument("--output", default=str(ROOT / "benchmarks" / "mu_design_results.md"))
    args = ap.parse_args(argv)
    t_all = time.perf_counter()
    cfg = load_config(str(ROOT / "config" / "config.yaml"))
    lines = ["# μ-synthesis of the manipulator (thesis 5.4.2): `benchmarks/bench_manip_mu.py`\n",
             f"Command: `OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 bench_manip_mu.py "
             f"{' '.join(argv if argv is not None else sys.argv[1:])}`; machine {platform.machine()}, "
             f"Python {platform.python_version()}, 2 cores shared with other jobs.\n"]
    if not args.no_design:
        design_report(cfg, args, lines)
        Path(args.output).write_text("\n".join(lines) + "\n")      # partial results survive a later failure
    if args.sweep:
        sweep(cfg, args, lines)
    lines.append(f"Total benchmark time: {time.perf_counter() - t_all:.1f} s\n")
    text = "\n".join(lines)
    print(text)
    Path(args.output).write_text(text + "\n")


if __name__ == "__main__":
    main()
