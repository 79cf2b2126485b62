"""Nonlinear manipulator simulation: joint angles against references, and torques."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
with np.load(snakemake.input.traces) as data:
    t, q_deg, u, target = data["t"], data["q_deg"], data["u"], data["target_deg"]
    initial = data["initial_deg"]
fig, (ax_q, ax_u) = new_figure(2, 1, figsize=(6.4, 6.0), sharex=True)
for j in range(2):
    ax_q.plot(t, q_deg[j], color=f"C{j}", label=rf"$q_{j + 1}$")
    ax_q.axhline(target[j], color=f"C{j}", linestyle="--", linewidth=0.8, label=rf"$q_{{d{j + 1}}}$")
    ax_u.plot(t, u[j], color=f"C{j}", label=rf"$u_{j + 1}$")
ax_q.set_ylabel("Joint angle (deg)")
ax_u.set_ylabel("Torque (N m)")
ax_u.set_xlabel("Time (s)")
ax_q.legend(loc="best", ncol=2)
ax_u.legend(loc="best")
ax_q.set_title(f"{snakemake.params.title}: ({initial[0]:g}, {initial[1]:g}) to ({target[0]:g}, {target[1]:g}) deg")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
