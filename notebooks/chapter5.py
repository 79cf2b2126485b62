# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Chapter 5 — the two-link manipulator
#
# A guided walk through chapter 5 of *Robust and gain-scheduled control using linear matrix
# inequalities*: the model (5.2), its linearization (5.3), the mixed-sensitivity H∞ design (5.4.1),
# μ-synthesis (5.4.2), the polytopic gain-scheduled design (5.4.3), the comparison (5.4.4) and the
# controller reduction (5.5), with Appendix B (the inertia matrix is never singular).
#
# Everything shown is **loaded from the pipeline's cache** (`results/`, `figures/`; run
# `snakemake -j2` first): this notebook never runs a synthesis.  A design that the pipeline does not
# build yet is reported as *not built yet*.  The small checks below recompute, in numpy/scipy, what
# the pipeline already verified (closed-loop stability, the H∞ norm by a second method), so that a
# reader does not have to take the stored numbers on trust.

# %%
import numpy as np

from guide import CONFIG, ROOT, fmt, result, show_figures, show_remaining_figures, table, weights_table
from lmicontrol import io
from lmicontrol.analysis.norms import hinf_norm, spectral_abscissa
from lmicontrol.cases import design_weights
from lmicontrol.interconnect import closed_loop

np.set_printoptions(precision=4, suppress=True)
print("repository:", ROOT)

# %% [markdown]
# ## 5.2 The model
#
# Two rigid links moving in a horizontal plane; the equations of motion (5.2.1)
# $H(q)\ddot q + C(q, \dot q)\dot q = \tau$ with the inertia matrix $H(q_2)$ of (5.2.2)–(5.2.4)
# and the parameters of Table 5.1.  Appendix B shows that $\det H(q_2) > 0$ for every $q_2$
# (Figure B.1), so $H^{-1}$ exists along every trajectory.

# %%
table("tables/table5_1.md")
show_figures("fig5_1")
det = result("manipulator/determinant_metrics.json")
if det is not None:
    print(f"min det H(q2) = {det['det_min']:.4f} (thesis, Figure B.1: 0.859); always positive: {det['always_positive']}")
show_figures("figB_1")

# %% [markdown]
# ## 5.3 Linearization
#
# At zero velocity and torque the linearization (5.3.3)–(5.3.4) depends on $q_2$ only:
# $A = \begin{bmatrix} 0 & I \\ 0 & 0 \end{bmatrix}$, $B = \begin{bmatrix} 0 \\ H(q_2)^{-1} \end{bmatrix}$,
# $C = [I\ 0]$ (descriptor form (5.4.1)–(5.4.4)): two double integrators coupled through $H^{-1}$.
# The H∞ design linearizes at $q_2 = 180°$.

# %%
path = result("manip_hinf/linear_plant.npz")
if path is not None:
    G, meta = io.read_statespace(path)
    print(f"linearized at q2 = {CONFIG['designs']['manip_hinf']['q2_deg']:g} deg: {G.nstates} states, "
          f"{G.ninputs} torques, {G.noutputs} joint angles")
    print("poles:", np.linalg.eigvals(G.A))
    print("B (the H^-1 block):\n", G.B[2:])

# %% [markdown]
# ## 5.4.1 Mixed-sensitivity H∞ design
#
# Weights of section 5.4.1 (unnumbered there), stated in the thesis as inverses: $W_1^{-1}$ bounds the sensitivity $S$,
# $W_2^{-1}$ the control effort $KS$, $W_3^{-1}$ the complementary sensitivity $T$ (Figure 5.2; the LFT
# form is Figure 5.3).  The controller minimizes $\gamma$ in
# $\|[W_1 S;\ W_2 K S;\ W_3 T]\|_\infty < \gamma$ by the LMIs (3.5.1)–(3.5.3) (the projection lemma
# with the coupling condition $\begin{bmatrix} R & I \\ I & S \end{bmatrix} \ge 0$).

# %%
weights_table(design_weights(CONFIG, "manip_hinf"))
show_figures("fig5_2", "fig5_3")

# %%
synthesis = result("manip_hinf/synthesis.json")
plant_path, controller_path = result("manip_hinf/plant.npz"), result("manip_hinf/controller.npz")
if synthesis is not None:
    print(f"gamma = {synthesis['gamma']:.4f} (thesis 0.9877), controller order {synthesis['order']} (thesis 10)")
if plant_path is not None and controller_path is not None:
    P, plant_meta = io.read_statespace(plant_path)
    K = io.read_controller(controller_path)
    nmeas, ncon = plant_meta["n_y"], plant_meta["n_u"]
    loop = closed_loop(P, K.system, nmeas=nmeas, ncon=ncon)
    norm, peak = hinf_norm(loop)
    print(f"recomputed here: closed-loop spectral abscissa {spectral_abscissa(loop.A):.3g} (< 0: stable), "
          f"H-infinity norm {norm:.4f} at {peak:.3g} rad/s (<= gamma {K.metadata['gamma']:.4f})")

# %% [markdown]
# The loop shapes (Figures 5.4–5.6), the linear step responses at the design point and at other
# angles (Figures 5.7–5.10: one controller, several $q_2$), and the nonlinear simulation from
# (0, 0) to (30°, 60°) (Figure 5.11).

# %%
show_figures("fig5_4", "fig5_5", "fig5_6")
linear = result("manip_hinf/linear_metrics.json")
if linear is not None:
    print(f"settling time at the design point: {linear['settling_time_s']:.2f} s (thesis: about 7 s)")
show_figures("fig5_7", "fig5_8", "fig5_9", "fig5_10", "fig5_11")

# %% [markdown]
# ## 5.4.2 μ-synthesis by D-K iteration
#
# The mass and inertia of the second link are uncertain (multiplicative uncertainty, Figure 5.12); the
# μ-controller is designed by D-K iteration (section 3.6.1) with the weights (5.4.5); robust stability
# and robust performance are read off μ plots (Figures 5.13–5.14), worst-case perturbations off
# Figures 5.15–5.18.

# %%
weights_table(design_weights(CONFIG, "manip_mu"))
mu = result("manip_mu/summary.json")
if mu is not None:
    print(f"mu controller: order {mu.get('order')} (thesis 36); peak of the robust-stability mu "
          f"{fmt(mu.get('mu_rs_peak'))} (thesis 1.28), of the robust-performance mu {fmt(mu.get('mu_rp_peak'))} "
          "(thesis 1.45)")
worst = result("manip_mu/worst_case.json")
if worst is not None:
    print("worst case:", ", ".join(f"{key} {fmt(value)}" for key, value in worst.items()
                                   if isinstance(value, (int, float))))
sweep = result("manip_mu/q2_sweep.json")
if sweep is not None:
    print(f"closed loop stable at every q2 of the sweep: {sweep.get('q2_stable')}; largest RS mu at "
          f"q2 = {sweep.get('q2_rs_peak_at')} deg")
show_figures("fig5_12", "fig5_13", "fig5_14", "fig5_15", "fig5_16", "fig5_17", "fig5_18", "fig5_19", "fig5_20")

# %% [markdown]
# ## 5.4.3 Polytopic gain-scheduled design
#
# The quasi-LPV descriptor model (5.4.17) $E(p)\dot x = A(p)x + Bu$ with the parameters of Table 5.2,
# a pre-filter (5.4.18) on the control signal (Figure 5.21), giving the augmented descriptor plant
# (5.4.19)–(5.4.20), the control structure of Figures 5.22–5.23, and one vertex controller per
# corner of the parameter box (section 4.2, vertex systems (4.2.3)): $K(p) = \sum_i \alpha_i(p) K_i$.  The parameters of the
# simulation follow the spiral of Figure 5.24.

# %%
table("tables/table5_2.md")
show_figures("fig5_21", "fig5_22", "fig5_23", "fig5_24")
for design in ("manip_lpv", "manip_lpv_exact"):
    lpv = result(f"{design}/synthesis.json")
    if lpv is None:
        continue
    # the independent checks of the scheduled controller: frozen points of the true descriptor plant and
    # quadstab (5.4.21) on the scheduled closed loop
    print(f"{design}: gamma = {lpv['gamma']:.4g} (LMI {lpv['gamma_lmi']:.4g}; thesis 1.87: docs/assumptions.md "
          f"items 33-35), order {lpv['order']}, {lpv['n_vertices']} vertices ({lpv['cover']} cover), "
          f"y = [{', '.join(lpv['measurement'])}]")
    print(f"  {lpv['frozen_points']} frozen points: all stable {lpv['frozen_all_stable']}, worst norm "
          f"{lpv['frozen_worst_norm']:.4g}, {lpv['frozen_n_above_gamma']} above gamma; quadstab (5.4.21) "
          f"certified {lpv['quadstab']} (margin {fmt(lpv['quadstab_margin'])})")
controller_path = result("manip_lpv/controller.npz")
if controller_path is not None:
    K = io.read_controller(controller_path)
    print(f"{K.kind} controller: {len(K.vertices)} vertex controllers of order {K.vertices[0].nstates} "
          f"on the box {dict(zip(K.box.names, zip(K.box.lower, K.box.upper)))}")
    print("max real part of the vertex controllers' poles:",
          max(spectral_abscissa(Ki.A) for Ki in K.vertices))
show_figures("fig5_25", "fig5_26")

# %% [markdown]
# ## 5.4.4 Comparison and 5.5 μ-controller reduction
#
# The three controllers side by side (Figure 5.27) and the μ-controller reduced from 36 states to 15
# and 10 by balanced truncation (Figures 5.28–5.30).

# %%
for design in ("manip_mu_r15", "manip_mu_r10"):
    reduced = result(f"{design}/reduction.json")
    if reduced is not None:
        print(f"{design}: order {reduced.get('order')} from {reduced.get('original_order')}, "
              f"error {fmt(reduced.get('reduction_error'))} (balanced-truncation bound {fmt(reduced.get('hsv_bound'))})")
show_figures("fig5_27", "fig5_28", "fig5_29", "fig5_30")

# %% [markdown]
# ## Other figures of this chapter
#
# Figures of chapter 5 (or beyond the thesis, for the manipulator and its μ design, e.g. the μ of the
# μ-controller for other uncertainty structures) registered in `config/figures.yaml`.

# %%
show_remaining_figures("Chapter 5", extras_matching=("manip", "mu"))
show_remaining_figures("Appendix B", extras_matching=("manip", "mu"))
