"""Figures 6.11, 6.12, 6.14: nonlinear RTAC responses with the gain-scheduled controller."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
titles = {"fig6_11": r"Nonlinear simulation, disturbance $d = \sin 2\pi t$",
          "fig6_12": r"Nonlinear simulation, disturbance $d = \sin 12t$",
          "fig6_14": "Nonlinear simulation, impulse disturbance (1 N s at t = 0)"}
with np.load(snakemake.input.traces) as data:
    t, theta, z, torque, d = data["t"], data["theta"], data["z"], data["torque"], data["disturbance"]
fig, axes = new_figure(3, 1, figsize=(6.4, 6.6), sharex=True)
axes[0].plot(t, np.rad2deg(theta))
axes[0].set_ylabel(r"$\theta$ (deg)")
axes[1].plot(t, 100 * z)
axes[1].set_ylabel("z (cm)")
axes[2].plot(t, torque, color="C0")
axes[2].set_ylabel("control N (N m)", color="C0")
if np.any(d != 0):
    # the disturbance (about 1 N) is two orders larger than the torque: its own axis
    twin = axes[2].twinx()
    twin.plot(t, d, color="0.6", linewidth=0.8)
    twin.set_ylabel("disturbance d (N)", color="0.4")
    twin.grid(False)
axes[2].set_xlabel("Time (s)")
axes[0].set_title(titles[snakemake.wildcards.fig])
save_figure(fig, snakemake.output, dpi=config["plots"]["dpi"])
