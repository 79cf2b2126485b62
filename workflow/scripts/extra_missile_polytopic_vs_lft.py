"""Figure extra_missile_polytopic_vs_lft: a_zv step responses of the polytopic (missile_poly) and LFT
(missile_gs) autopilots along trajectories 1 (solid) and 2 (dashed), both gamma values in the legend."""
import numpy as np

from lmicontrol.io import read_json
from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
fig, (ax_a, ax_d) = new_figure(2, 1, figsize=(6.4, 5.6), sharex=True)
step = None
for key, color, name in (("poly", "C0", "polytopic (4.2)"), ("lft", "C1", "LFT (4.3)")):
    with np.load(snakemake.input[f"{key}_traces"]) as data:
        d = {k: data[k] for k in data.files}
    gamma = read_json(snakemake.input[f"{key}_synthesis"])["gamma"]
    step = float(d["reference_step"])
    for traj, style in (("trajectory_1", "-"), ("trajectory_2", "--")):
        label = rf"{name}, $\gamma$ = {gamma:.4g}, {traj.replace('_', ' ')}"
        ax_a.plot(d[f"{traj}_t"], d[f"{traj}_a_zv"], style, color=color, label=label)
        ax_d.plot(d[f"{traj}_t"], d[f"{traj}_delta_m"], style, color=color, label=label)
ax_a.axhline(step, color="k", linewidth=0.8, linestyle=":", label="reference")
ax_a.set_ylabel(r"$a_{zv}$ (normalized)")
ax_d.set_ylabel(r"$\delta_m$ (fin deflection, normalized units)")
ax_d.set_xlabel("Time (s)")
ax_a.set_title("Missile autopilot: polytopic against LFT gain scheduling")
ax_a.legend(loc="lower right", fontsize="small")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
