"""Figure 6.2: sigma-plot of the open-loop map d -> [theta z]^T at theta = pi/4 (section 6.2)."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure, magnitude_db, frequency_axis

config = setup_script(snakemake)
with np.load(snakemake.input.sigma) as data:
    omega, sv = data["omega"], data["sigma"]
    resonance, uncoupled = float(data["resonance"]), float(data["uncoupled"])
    lo, hi = (float(v) for v in data["omega_range"])
    theta_deg = float(data["theta_deg"])
fig, ax = new_figure()
ax.plot(omega, magnitude_db(sv), label=r"$\bar\sigma$ of $d \to [\theta\ z]^T$")
ax.axvline(resonance, color="C3", linestyle="--", linewidth=1,
           label=f"resonance {resonance:.2f} rad/s")
ax.axvline(uncoupled, color="0.4", linestyle=":", linewidth=1,
           label=r"$\sqrt{k/(M+m)}$" + f" = {uncoupled:.2f} rad/s")
frequency_axis(ax)
ax.set_xlim(lo, hi)
ax.set_title(rf"Open-loop $\sigma$-plot at $\theta = {theta_deg:g}^\circ$, $\dot\theta = 0$")
ax.legend(loc="lower left")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
