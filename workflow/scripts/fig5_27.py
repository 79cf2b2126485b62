"""Figure 5.27: the H-infinity (dashed), mu (dotted) and LPV (solid) controllers on the same nonlinear move."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)


def degrees(path):
    with np.load(path) as d:
        if "q_deg" in d.files:
            return d["t"], d["q_deg"], d["u"], d["target_deg"]
        q = d["q"] if str(d["unit"]) == "deg" else np.rad2deg(d["q"])
        target = d["target"] if str(d["unit"]) == "deg" else np.rad2deg(d["target"])
        return d["t"], q, d["u"], target


runs = [("H∞", snakemake.input.hinf, "--"), ("μ", snakemake.input.mu, ":"), ("LPV", snakemake.input.lpv, "-")]
fig, (ax_q, ax_u) = new_figure(2, 1, figsize=(6.4, 6.4), sharex=True)
t_end = min(degrees(path)[0][-1] for _, path, _ in runs)
for name, path, style in runs:
    t, q, u, target = degrees(path)
    keep = t <= t_end
    for j in range(2):
        ax_q.plot(t[keep], q[j, keep], color=f"C{j}", linestyle=style, label=f"q{'₁₂'[j]}, {name}")
        ax_u.plot(t[keep], u[j, keep], color=f"C{j}", linestyle=style, label=f"u{'₁₂'[j]}, {name}")
for j in range(2):
    ax_q.axhline(target[j], color="0.5", linewidth=0.6)
ax_q.set_ylabel("Joint angle (deg)")
ax_u.set_ylabel("Torque (N m)")
ax_u.set_xlabel("Time (s)")
ax_q.legend(loc="best", ncol=3, fontsize=8)
ax_u.legend(loc="best", ncol=3, fontsize=8)
ax_q.set_title("H∞ (dashed), μ (dotted) and LPV (solid) controllers, (0, 0) to (30, 60) deg")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
