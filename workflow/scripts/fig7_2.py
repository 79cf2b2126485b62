"""Figure 7.2: parameter trajectories 1 (solid) and 2 (dashed): in the (Z_alpha, M_alpha) box and in time."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
with np.load(snakemake.input.trajectories) as data:
    d = {k: data[k] for k in data.files}
(zl, zh), (ml, mh) = d["Z_alpha_bounds"], d["M_alpha_bounds"]
fig, axes = new_figure(2, 2, figsize=(9.0, 4.8), gridspec_kw={"width_ratios": [1.2, 1]})
gs = axes[0, 0].get_gridspec()
for ax in axes[:, 0]:
    ax.remove()
plane = fig.add_subplot(gs[:, 0])
plane.plot([zl, zh, zh, zl, zl], [ml, ml, mh, mh, ml], color="0.5", linewidth=1, label="design box")
styles = (("trajectory_1", "-", "C0", "trajectory 1 (spiral)"), ("trajectory_2", "--", "C1", "trajectory 2 (corners)"))
for name, style, color, label in styles:
    plane.plot(d[f"{name}_Z_alpha"], d[f"{name}_M_alpha"], style, color=color, label=label)
    plane.plot(d[f"{name}_Z_alpha"][0], d[f"{name}_M_alpha"][0], "o", color=color)
    axes[0, 1].plot(d["t"], d[f"{name}_Z_alpha"], style, color=color)
    axes[1, 1].plot(d["t"], d[f"{name}_M_alpha"], style, color=color)
plane.set_xlabel(r"$Z_\alpha$ (1/s)")
plane.set_ylabel(r"$M_\alpha$ (1/s$^2$)")
plane.set_xlim(zl - 0.2, zh + 0.2)
plane.set_ylim(ml - 5, mh + 15)
plane.legend(loc="upper left", fontsize=8, ncol=1)
plane.set_title("Parameter plane (markers at t = 0)")
axes[0, 1].set_ylabel(r"$Z_\alpha$ (1/s)")
axes[1, 1].set_ylabel(r"$M_\alpha$ (1/s$^2$)")
axes[1, 1].set_xlabel("Time (s)")
axes[0, 1].set_title("Parameters against time")
fig.suptitle("Parameter trajectories 1 (solid), 2 (dashed)")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
