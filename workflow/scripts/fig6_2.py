"""Figure 6.2: sigma-plot of the open-loop map d -> [theta z]^T at theta = pi/4 (section 6.2)."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.io import read_statespace, write_json
from lmicontrol.plotting import new_figure, save_figure, sigma, magnitude_db, frequency_axis

config = setup_script(snakemake)
plant, meta = read_statespace(snakemake.input.plant)
disturbance_to_outputs = plant[:, 0]  # input F = d, outputs [theta, z]
lo, hi = config["rtac"]["open_loop_sigma"]["omega_range"]
# the undamped resonance is a pole on the imaginary axis: find it from the eigenvalues
eigs = np.linalg.eigvals(plant.A)
resonance = float(np.max(np.abs(eigs.imag)))
omega = np.unique(np.concatenate([
    np.logspace(np.log10(lo), np.log10(hi), config["plots"]["frequency_points"]),
    resonance * (1 + np.linspace(-0.02, 0.02, 81)),
]))
omega = omega[np.abs(omega - resonance) > 1e-6 * resonance]
sv = sigma(disturbance_to_outputs, omega)[:, 0]

P = config["rtac"]["parameters"]
uncoupled = float(np.sqrt(P["k"] / (P["M"] + P["m"])))
fig, ax = new_figure()
ax.plot(omega, magnitude_db(sv), label=r"$\bar\sigma$ of $d \to [\theta\ z]^T$")
ax.axvline(resonance, color="C3", linestyle="--", linewidth=1,
           label=f"resonance {resonance:.2f} rad/s")
ax.axvline(uncoupled, color="0.4", linestyle=":", linewidth=1,
           label=r"$\sqrt{k/(M+m)}$" + f" = {uncoupled:.2f} rad/s")
frequency_axis(ax)
ax.set_xlim(lo, hi)
ax.set_title(rf"Open-loop $\sigma$-plot at $\theta = {meta['theta_deg']:g}^\circ$, $\dot\theta = 0$")
ax.legend(loc="lower left")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])

write_json(snakemake.output.metrics, {
    "theta_deg": meta["theta_deg"],
    "resonance_rad_s": resonance,
    "uncoupled_frequency_rad_s": uncoupled,
    "sigma_at_1_rad_s_db": float(magnitude_db(sigma(disturbance_to_outputs, np.array([1.0]))[0, 0])),
    "integrator_poles": int(np.sum(np.abs(eigs) < 1e-6)),
})
