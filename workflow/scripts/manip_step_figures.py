"""Linear step responses of the manipulator H-infinity loop (Figures 5.7 and 5.8)."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
fig_name = snakemake.wildcards.fig
with np.load(snakemake.input.traces) as data:
    t, q2_values, outputs, controls = data["t"], data["q2_deg"], data["outputs"], data["controls"]
    amplitude, design_q2 = data["amplitude"], float(data["design_q2_deg"])

fig, axes = new_figure(2, 2, figsize=(8.0, 5.6), sharex=True)
selected = [int(np.argmin(np.abs(q2_values - design_q2)))] if fig_name == "fig5_7" else range(len(q2_values))
for color, i in enumerate(selected):
    label = rf"$q_2 = {q2_values[i]:g}^\circ$"
    for j in range(2):
        axes[0, j].plot(t, outputs[i, j], color=f"C{color}", label=label)
        axes[1, j].plot(t, controls[i, j], color=f"C{color}", label=label)
for j in range(2):
    axes[0, j].axhline(amplitude[j], color="k", linestyle="--", linewidth=0.8, label="reference")
    axes[0, j].set_ylabel(rf"$q_{j + 1}$ (rad)")
    axes[1, j].set_ylabel(rf"$u_{j + 1}$ (N m)")
    axes[1, j].set_xlabel("Time (s)")
    axes[0, j].set_title(f"Joint {j + 1}")
axes[0, 0].legend(loc="lower right")
title = (rf"Linear step response at the design point $q_2 = {design_q2:g}^\circ$" if fig_name == "fig5_7"
         else "Small-signal step responses for several $q_2$, same controller")
fig.suptitle(title + f" (step {amplitude[0]:g}, {amplitude[1]:g} rad)")
save_figure(fig, snakemake.output, dpi=config["plots"]["dpi"])
