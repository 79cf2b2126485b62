"""Figure 6.6: impulse response of the RTAC H-infinity closed loop."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
with np.load(snakemake.input.traces) as data:
    t, theta, z, torque = data["t"], data["theta"], data["z"], data["torque"]
fig, axes = new_figure(3, 1, figsize=(6.4, 6.4), sharex=True)
axes[0].plot(t, np.rad2deg(theta))
axes[0].set_ylabel(r"$\theta$ (deg)")
axes[1].plot(t, 100 * z)
axes[1].set_ylabel("z (cm)")
axes[2].plot(t, torque)
axes[2].set_ylabel("N (N m)")
axes[2].set_xlabel("Time (s)")
axes[0].set_title("Closed-loop impulse response (1 N s impulse of the force F)")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
