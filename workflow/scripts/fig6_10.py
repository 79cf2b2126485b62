"""Figure 6.10: open- and closed-loop sigma of d -> [theta z]^T at a frozen operating point, with W3^-1."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.cases import design_weights, rtac
from lmicontrol.io import read_controller
from lmicontrol.interconnect import disturbance_closed_loop
from lmicontrol.plotting import new_figure, save_figure, sigma, magnitude_db, frequency_axis

config = setup_script(snakemake)
design = config["designs"]["rtac_gs"]
controller = read_controller(snakemake.input.controller)
theta0 = np.deg2rad(design["frozen_theta_deg"])
linear = rtac.model(config).linearize(theta0)
p_frozen = np.array([np.cos(theta0), 0.0])
frozen_controller = controller.frozen(p_frozen)
closed = disturbance_closed_loop(linear, frozen_controller, 1)[:2, :]
lo, hi = design["omega_range"]
omega = np.logspace(np.log10(lo), np.log10(hi), config["plots"]["frequency_points"])
resonance = float(np.max(np.abs(np.linalg.eigvals(linear.A).imag)))
omega = np.sort(np.concatenate([omega, resonance * (1 + np.linspace(-0.01, 0.01, 21))]))
fig, ax = new_figure()
ax.plot(omega, magnitude_db(sigma(linear[:, 0], omega)[:, 0]), color="0.5",
        label=f"open loop (undamped, pole at {resonance:.2f} rad/s)")
ax.plot(omega, magnitude_db(sigma(closed, omega)[:, 0]), color="C0", label="closed loop (gain-scheduled)")
ax.plot(omega, magnitude_db(1.0 / design_weights(config, "rtac_gs")["W3"](1j * omega)), "k--", label=r"$|W_3^{-1}|$")
frequency_axis(ax)
ax.set_xlim(lo, hi)
ax.set_ylim(-120, 60)  # the undamped open loop is unbounded at its resonance
ax.set_title(rf"$d \to [\theta\ z]^T$ frozen at $\theta = {design['frozen_theta_deg']:g}^\circ$, $\dot\theta = 0$")
ax.legend(loc="lower left")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
