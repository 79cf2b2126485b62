"""Figures 6.13, 6.15: the scheduling parameter p2 = theta_dot sin theta during a simulation, with its bounds."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
titles = {"fig6_13": r"Parameter $p_2$ during the response to $d = \sin 12t$",
          "fig6_15": r"Parameter $p_2$ during the response to an impulse disturbance"}
with np.load(snakemake.input.traces) as data:
    t, p, lower, upper = data["t"], data["p"], data["p_lower"], data["p_upper"]
fig, ax = new_figure()
ax.plot(t, p[1], label=r"$p_2 = \dot\theta \sin\theta$")
ax.axhline(upper[1], color="C3", linestyle="--", linewidth=1, label="design bounds (Table 6.2)")
ax.axhline(lower[1], color="C3", linestyle="--", linewidth=1)
ax.set_ylim(1.5 * lower[1], 1.5 * upper[1])  # room for the legend above the bound
ax.set_xlabel("Time (s)")
ax.set_ylabel(r"$p_2$ (rad/s)")
ax.set_title(titles[snakemake.wildcards.fig])
ax.legend(loc="upper right", ncol=2)
save_figure(fig, snakemake.output, dpi=config["plots"]["dpi"])
