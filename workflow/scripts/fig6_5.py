"""Figure 6.5: closed-loop 'sensitivity' d -> [theta z]^T of the RTAC H-infinity design and W3^-1."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.cases import design_weights
from lmicontrol.io import read_controller, read_statespace
from lmicontrol.interconnect import disturbance_closed_loop
from lmicontrol.plotting import new_figure, save_figure, sigma, magnitude_db, frequency_axis

config = setup_script(snakemake)
design = config["designs"]["rtac_hinf"]
linear, meta = read_statespace(snakemake.input.linear)
controller = read_controller(snakemake.input.controller).frozen()
weights = design_weights(config, "rtac_hinf")
lo, hi = design["analysis"]["omega_range"]
omega = np.logspace(np.log10(lo), np.log10(hi), config["plots"]["frequency_points"])
closed = disturbance_closed_loop(linear, controller, 1)[:2, :]
fig, ax = new_figure()
ax.plot(omega, magnitude_db(sigma(closed, omega)[:, 0]), label=r"$\bar\sigma(S)$, $d \to [\theta\ z]^T$ closed loop")
ax.plot(omega, magnitude_db(sigma(linear[:, 0], omega)[:, 0]), color="0.6", linewidth=1,
        label="open loop")
ax.plot(omega, magnitude_db(1.0 / weights["W3"](1j * omega)), "k--", label=r"$|W_3^{-1}|$")
frequency_axis(ax)
ax.set_xlim(lo, hi)
ax.set_ylim(-100, 40)
ax.set_title(rf"RTAC H$_\infty$ design at $\theta = {meta['theta_deg']:g}^\circ$: S and $W_3^{{-1}}$")
ax.legend(loc="lower left")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
