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
# # Chapter 7 — the missile autopilot
#
# A guided walk through chapter 7: the pitch-axis missile model with the aerodynamic coefficients
# $Z_\alpha$, $M_\alpha$ as scheduling parameters (section 7.2), the LFT gain-scheduled autopilot
# (7.3.1) and its assessment along two parameter trajectories (7.3.2).
#
# Everything shown is **loaded from the pipeline's cache** (`results/`, `figures/`; run
# `snakemake -j2` first): no synthesis is run here, and a result the pipeline does not build yet is
# reported as *not built yet*.  The checks below recompute in numpy/scipy what the pipeline verified.

# %%
import numpy as np

from guide import CONFIG, ROOT, frozen_lft_check, result, show_figures, show_remaining_figures, weights_table
from lmicontrol import io
from lmicontrol.cases import design_weights

np.set_printoptions(precision=4, suppress=True)
print("repository:", ROOT)

# %% [markdown]
# ## 7.2 The model and the parameter box
#
# The short-period dynamics depend on $Z_\alpha$ and $M_\alpha$, which vary over the flight envelope
# within the bounds of section 7.2; the autopilot of Figure 7.1 tracks the normal acceleration
# reference $a_{zv}$.

# %%
print("parameter box (section 7.2):", CONFIG["missile"]["parameter_bounds"])
show_figures("fig7_1")

# %% [markdown]
# ## 7.3.1 Problem specification and synthesis
#
# Mixed sensitivity on the tracking loop, $\left\| [W_1 S;\ W_2 K S] \right\|_\infty < \gamma$ (7.3.1),
# with $W_1(s) = 2.01/(s + 0.201)$ (7.3.2) and the high-pass $W_2$ of (7.3.3).  The parameters enter as
# an upper LFT (4.3.1)–(4.3.2) and the controller is scheduled as $u = F_l(K(s), \Theta)\, y$ (4.3.6),
# from the LMIs (4.3.9)–(4.3.12).  The thesis reports γ = 0.33 (docs/assumptions.md item 25).

# %%
weights_table(design_weights(CONFIG, "missile_gs"))
synthesis = result("missile_gs/synthesis.json")
if synthesis is not None:
    print(f"gamma = {synthesis['gamma']:.4f} (thesis 0.33), LMI optimum {synthesis['gamma_lmi']:.4f}, "
          f"order {synthesis['order']} (thesis 6)")
    print(f"worst frozen closed-loop norm {synthesis['frozen_worst_norm']:.4f} over "
          f"{synthesis['frozen_points']} frozen parameter values")
plant_path, controller_path = result("missile_gs/plant.npz"), result("missile_gs/controller.npz")
if plant_path is not None and controller_path is not None:
    P, meta = io.read_statespace(plant_path)
    K = io.read_controller(controller_path)
    print(f"{K.kind} controller, blocks {K.block_sizes}")
    corners = K.box.denormalize(K.box.normalized_corners())
    frozen_lft_check(P, meta, K, (K.box.centre, *corners), label="(Z_alpha, M_alpha)")

# %% [markdown]
# ## 7.3.2 Assessment along parameter trajectories
#
# Trajectory 1 is the spiral of section 7.3.2; trajectory 2 is not defined in the thesis and is a
# piecewise-linear path through the corners of the box (docs/assumptions.md item 18).  Step of the
# $a_{zv}$ reference along both (Figure 7.3; the specification is settling within about 0.5 s).

# %%
show_figures("fig7_2")
runs = result("missile_gs/simulation_metrics.json")
if runs is not None:
    for name, run in runs.items():
        print(f"{name}: settling {run['settling_time_s']:.3f} s (2 % band), "
              f"{run['settling_time_5pct_s']:.3f} s (5 % band), final value {run['final_value']:.3f}, "
              f"parameters inside the box: {run['parameters_inside_box']}")
show_figures("fig7_3")

# %% [markdown]
# ## Other figures of this chapter
#
# Figures of chapter 7 (or beyond the thesis, for the missile) registered in `config/figures.yaml`
# after this notebook was written.

# %%
show_remaining_figures("Chapter 7", extras_matching=("missile",))
