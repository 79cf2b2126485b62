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
# # Chapter 6 — the RTAC benchmark
#
# A guided walk through chapter 6: the rotational/translational actuator (RTAC, section 6.2), an H∞
# design at one arm angle (6.3) with its γ(θ) sweep, and the LFT gain-scheduled design over the
# parameter box of Table 6.2 (6.4).
#
# Everything shown is **loaded from the pipeline's cache** (`results/`, `figures/`; run
# `snakemake -j2` first): no synthesis is run here, and a design the pipeline does not build yet is
# reported as *not built yet*.  The checks below recompute in numpy/scipy what the pipeline verified.

# %%
import numpy as np

from guide import CONFIG, ROOT, frozen_lft_check, result, show_figures, show_remaining_figures, weights_table, table
from lmicontrol import io
from lmicontrol.analysis.norms import hinf_norm, spectral_abscissa
from lmicontrol.cases import design_weights
from lmicontrol.interconnect import closed_loop

np.set_printoptions(precision=4, suppress=True)
print("repository:", ROOT)

# %% [markdown]
# ## 6.2 The model
#
# A cart of mass $M$ on a spring $k$ carries a proof mass $m$ on an arm of eccentricity $e$, driven by
# the torque $N$ (Figure 6.1).  The equations of motion are (6.2.1)–(6.2.2),
# $(M+m)\ddot z + kz = -me(\ddot\theta\cos\theta - \dot\theta^2\sin\theta) + F$, and in descriptor form
# (6.2.3) with the scheduling parameters $p_1 = \cos\theta$, $p_2 = \dot\theta\sin\theta$.  The
# disturbance $d$ is the force $F$ on the cart (docs/assumptions.md item 3).

# %%
table("tables/table6_1.md")
show_figures("fig6_1")
path = result("rtac/open_loop_plant.npz")
if path is not None:
    G, meta = io.read_statespace(path)
    omega = np.abs(np.linalg.eigvals(G.A).imag)
    print(f"open loop at theta = {CONFIG['rtac']['open_loop_sigma']['theta_deg']:g} deg: {G.nstates} states, "
          f"poles on the imaginary axis at {np.unique(np.round(omega[omega > 0], 3))} rad/s")
metrics = result("rtac/open_loop_metrics.json")
if metrics is not None:
    print(f"resonance {metrics['resonance_rad_s']:.2f} rad/s (thesis: 'approximately 12', Figure 6.2); "
          f"sqrt(k/(M+m)) = {metrics['uncoupled_frequency_rad_s']:.2f} rad/s")
show_figures("fig6_2")

# %% [markdown]
# ## 6.3 H∞ design at a fixed angle
#
# The plant linearized at $\theta = 45°$, the interconnection of Figure 6.3 (LFT form, Figure 6.4) with
# the weights of section 6.3, and the LMI synthesis (3.5.1)–(3.5.3).  Figure 6.5 compares the
# closed-loop mapping $d \to [\theta\ z]^T$ with $W_3^{-1}$; Figure 6.6 is the impulse response.

# %%
weights_table(design_weights(CONFIG, "rtac_hinf"))
show_figures("fig6_3", "fig6_4")
synthesis = result("rtac_hinf/synthesis.json")
plant_path, controller_path = result("rtac_hinf/plant.npz"), result("rtac_hinf/controller.npz")
if synthesis is not None:
    print(f"gamma = {synthesis['gamma']:.4f} (thesis 0.735), controller order {synthesis['order']}")
if plant_path is not None and controller_path is not None:
    P, plant_meta = io.read_statespace(plant_path)
    K = io.read_controller(controller_path)
    loop = closed_loop(P, K.system, nmeas=plant_meta["n_y"], ncon=plant_meta["n_u"])
    norm, peak = hinf_norm(loop)
    print(f"recomputed here: spectral abscissa {spectral_abscissa(loop.A):.3g} (< 0: stable), "
          f"H-infinity norm {norm:.4f} at {peak:.3g} rad/s (<= gamma {K.metadata['gamma']:.4f})")
impulse = result("rtac_hinf/impulse_metrics.json")
if impulse is not None:
    print(f"impulse response settles in {impulse['settling_time_s']:.2f} s (thesis: about 2 s)")
show_figures("fig6_5", "fig6_6")

# %% [markdown]
# One design per arm angle: γ grows towards θ = ±90°, where the arm no longer couples into the cart
# (Figure 6.7).

# %%
sweep = result("rtac_hinf/gamma_sweep.json")
if sweep is not None:
    gammas = np.asarray(sweep["gamma"])
    print(f"{len(gammas)} designs; smallest gamma {sweep['gamma_min']:.4f} at theta = "
          f"{sweep['theta_at_gamma_min_deg']:g} deg; at the ends of the sweep {gammas[0]:.3g}, {gammas[-1]:.3g}")
show_figures("fig6_7")

# %% [markdown]
# ## 6.4 LFT gain-scheduled design
#
# The parameters enter the plant as an upper LFT $F_u(P(s), \Theta)$ (4.3.1) with
# $\Theta = \mathrm{blockdiag}(\theta_1 I_{r_1}, \theta_2 I_{r_2})$ (4.3.2), the normalized $p_1, p_2$ of
# Table 6.2; the controller is scheduled the same way, $u = F_l(K(s), \Theta)\, y$ (4.3.6), from the
# LMIs (4.3.9)–(4.3.12) (Figures 6.8–6.9).  The thesis's γ = 2.9 is out of reach of these LMIs on
# Table 6.2's box (docs/assumptions.md item 23).

# %%
table("tables/table6_2.md")
weights_table(design_weights(CONFIG, "rtac_gs"))
show_figures("fig6_8", "fig6_9")
gs = result("rtac_gs/synthesis.json")
if gs is not None:
    print(f"gamma = {gs['gamma']:.4g} (thesis 2.9), order {gs['order']}; worst frozen closed-loop norm "
          f"{gs['frozen_worst_norm']:.4g} over {gs['frozen_points']} frozen parameter values")
plant_path, controller_path = result("rtac_gs/plant.npz"), result("rtac_gs/controller.npz")
if plant_path is not None and controller_path is not None:
    P, meta = io.read_statespace(plant_path)
    K = io.read_controller(controller_path)
    print(f"{K.kind} controller, blocks {K.block_sizes} on the box "
          f"{dict(zip(K.box.names, zip(K.box.lower, K.box.upper)))}")
    frozen_lft_check(P, meta, K, (K.box.centre, np.asarray(K.box.lower), np.asarray(K.box.upper)))

# %% [markdown]
# The frozen closed loop at θ = 45° (Figure 6.10), and nonlinear simulations with the controller
# scheduled by the measured $p(x)$ (Figures 6.11–6.15).

# %%
show_figures("fig6_10")
runs = result("rtac_gs/simulation_metrics.json")
if runs is not None:
    for name, run in runs.items():
        print(f"{name}: peak theta {run['peak_theta_deg']:.1f} deg, p inside the design box: {run['inside_design_box']}")
show_figures("fig6_11", "fig6_12", "fig6_13", "fig6_14", "fig6_15")

# %% [markdown]
# ## Other figures of this chapter
#
# Figures of chapter 6 (or beyond the thesis, for the RTAC, e.g. the gridded LPV design `rtac_lpv`)
# registered in `config/figures.yaml` after this notebook was written.

# %%
lpv = result("rtac_lpv/synthesis.json")
if lpv is not None:
    print({key: value for key, value in lpv.items() if isinstance(value, (int, float))})
show_remaining_figures("Chapter 6", extras_matching=("rtac",))
