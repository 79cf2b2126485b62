"""sigma of the open-loop map d -> [theta z]^T at the linearization angle (section 6.2): data and metrics of Figure 6.2."""
import numpy as np

from lmicontrol.io import read_statespace, write_json, write_npz
from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import magnitude_db, sigma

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
write_npz(snakemake.output.sigma, omega=omega, sigma=sv, resonance=resonance, uncoupled=uncoupled,
          omega_range=np.asarray([lo, hi], float), theta_deg=meta["theta_deg"])
write_json(snakemake.output.metrics, {
    "theta_deg": meta["theta_deg"],
    "resonance_rad_s": resonance,
    "uncoupled_frequency_rad_s": uncoupled,
    "sigma_at_1_rad_s_db": float(magnitude_db(sigma(disturbance_to_outputs, np.array([1.0]))[0, 0])),
    "integrator_poles": int(np.sum(np.abs(eigs) < 1e-6)),
})
