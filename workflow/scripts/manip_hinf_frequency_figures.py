"""Frequency-domain figures of the manipulator H-infinity design (section 5.4.1).

fig5_4: S and W1^-1; fig5_5: T and W3^-1; fig5_6: sigma(K);
fig5_9 / fig5_10: S / T at several q2 with the same controller.
"""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.cases import design_weights, manipulator
from lmicontrol.io import read_controller, read_statespace
from lmicontrol.interconnect import feedback_loops
from lmicontrol.plotting import new_figure, save_figure, sigma, magnitude_db, frequency_axis

config = setup_script(snakemake)
design = config["designs"]["manip_hinf"]
fig_name = snakemake.wildcards.fig
robot = manipulator.model(config)
controller = read_controller(snakemake.input.controller).frozen()
design_plant, _ = read_statespace(snakemake.input.linear)
weights = design_weights(config, "manip_hinf")
lo, hi = design["analysis"]["omega_range"]
omega = np.logspace(np.log10(lo), np.log10(hi), config["plots"]["frequency_points"])
fig, ax = new_figure()


def plot_sigmas(system, label, **style):
    sv = magnitude_db(sigma(system, omega))
    lines = ax.plot(omega, sv[:, 0], label=label, **style)
    for k in range(1, sv.shape[1]):
        ax.plot(omega, sv[:, k], color=lines[0].get_color(), linestyle=style.get("linestyle", "-"),
                linewidth=style.get("linewidth", 1.5) * 0.7)


if fig_name in ("fig5_4", "fig5_5"):
    loop = "S" if fig_name == "fig5_4" else "T"
    weight = weights["W1"] if loop == "S" else weights["W3"]
    plot_sigmas(feedback_loops(design_plant, controller)[loop], rf"$\sigma_i({loop})$, $q_2 = {design['q2_deg']:g}^\circ$")
    ax.plot(omega, magnitude_db(1.0 / weight(1j * omega)), "k--",
            label=rf"$|W_{{{1 if loop == 'S' else 3}}}^{{-1}}|$")
    ax.set_title("Sensitivity S and $W_1^{-1}$" if loop == "S" else "Complementary sensitivity T and $W_3^{-1}$")
elif fig_name == "fig5_6":
    plot_sigmas(controller, r"$\sigma_i(K)$")
    ax.set_title(rf"Singular values of the H$_\infty$ controller K ({controller.nstates} states)")
else:
    loop = "S" if fig_name == "fig5_9" else "T"
    for i, q2 in enumerate(design["analysis"]["q2_deg"]):
        loops = feedback_loops(robot.linearize(0.0, np.deg2rad(q2)), controller)
        sv = magnitude_db(sigma(loops[loop], omega))
        ax.plot(omega, sv[:, 0], color=f"C{i}", label=rf"$q_2 = {q2:g}^\circ$")
        ax.plot(omega, sv[:, 1], color=f"C{i}", linewidth=0.8, linestyle=":")
    weight = weights["W1"] if loop == "S" else weights["W3"]
    ax.plot(omega, magnitude_db(1.0 / weight(1j * omega)), "k--",
            label=rf"$|W_{{{1 if loop == 'S' else 3}}}^{{-1}}|$")
    ax.set_title(("Sensitivity S" if loop == "S" else "Complementary sensitivity T")
                 + " for several $q_2$, same controller")
frequency_axis(ax)
ax.set_xlim(lo, hi)
ax.legend(loc="best")
save_figure(fig, snakemake.output, dpi=config["plots"]["dpi"])
