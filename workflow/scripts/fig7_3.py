"""Figure 7.3: a_zv step responses with the LFT autopilot along trajectories 1 (solid) and 2 (dashed)."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
with np.load(snakemake.input.traces) as data:
    d = {k: data[k] for k in data.files}
fig, (ax_a, ax_d) = new_figure(2, 1, figsize=(6.4, 5.6), sharex=True)
for name, style, label in (("trajectory_1", "-", "trajectory 1"), ("trajectory_2", "--", "trajectory 2")):
    ax_a.plot(d[f"{name}_t"], d[f"{name}_a_zv"], style, label=label)
    ax_d.plot(d[f"{name}_t"], d[f"{name}_delta_m"], style, label=label)
ax_a.axhline(float(d["reference_step"]), color="k", linewidth=0.8, linestyle=":", label="reference")
ax_a.set_ylabel(r"$a_{zv}$ (normalized)")
ax_d.set_ylabel(r"$\delta_m$ (fin deflection, normalized units)")
ax_d.set_xlabel("Time (s)")
ax_a.set_title("Step response of the gain-scheduled missile autopilot")
ax_a.legend(loc="lower right")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
