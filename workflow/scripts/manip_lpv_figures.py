"""Figures 5.25 and 5.26: the polytopic gain-scheduled manipulator loop -- joint angles, torques, parameters."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
with np.load(snakemake.input.traces) as data:
    t, q, u, p = data["t"], data["q"], data["u"], data["p"]
    target, initial = data["target"], data["initial"]
    lower, upper = data["box_lower"], data["box_upper"]
    unit = str(data["unit"])
fig, (ax_q, ax_u, ax_p) = new_figure(3, 1, figsize=(6.4, 7.6), sharex=True)
for j in range(2):
    ax_q.plot(t, q[j], color=f"C{j}", label=rf"$q_{j + 1}$")
    ax_q.axhline(target[j], color=f"C{j}", linestyle="--", linewidth=0.8, label=rf"$r_{j + 1}$")
    ax_u.plot(t, u[j], color=f"C{j}", label=rf"$u_{j + 1}$")
for j in range(p.shape[0]):
    ax_p.plot(t, p[j] / upper[j], color=f"C{j + 2}", linewidth=1.0, label=rf"$p_{j + 1} / {upper[j]:g}$")
ax_p.axhline(1.0, color="k", linestyle="--", linewidth=0.8, label="box of Table 5.2")
ax_p.axhline(-1.0, color="k", linestyle="--", linewidth=0.8)
ax_q.set_ylabel(f"Joint angle ({unit})")
ax_u.set_ylabel("Torque (N m)")
ax_p.set_ylabel("Parameter / bound")
ax_p.set_xlabel("Time (s)")
ax_q.legend(loc="best", ncol=2)
ax_u.legend(loc="best")
ax_p.legend(loc="best", ncol=2)
ax_q.set_title(snakemake.params.title)
if snakemake.params.log_time:
    for ax in (ax_q, ax_u, ax_p):
        ax.set_xscale("symlog", linthresh=0.01)
        ax.set_xlim(0.0, t[-1])
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
