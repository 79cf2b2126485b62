"""Figure B.1: det H(q2) over q2 in [0, 2 pi] (Appendix B, (B.0.1))."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.models import ManipulatorParameters, TwoLinkManipulator
from lmicontrol.plotting import new_figure, save_figure
from lmicontrol.io import write_json

config = setup_script(snakemake)
robot = TwoLinkManipulator(ManipulatorParameters.from_config(config["manipulator"]["parameters"]))
q2 = np.linspace(0.0, 2.0 * np.pi, config["manipulator"]["determinant_plot"]["points"])
det = robot.inertia_determinant(q2)
# the minimum of (B.0.1) is analytic: (a3 cos q2 + a4 sin q2)^2 peaks at a3^2 + a4^2
a1, a2, a3, a4 = robot.params.inertia_constants
det_min_exact = a1 * a2 - a2 ** 2 - (a3 ** 2 + a4 ** 2)
q2_at_min = np.mod(np.arctan2(a4, a3), np.pi)

fig, ax = new_figure()
ax.plot(np.rad2deg(q2), det, label=r"$\det H(q_2)$")
ax.axhline(0.0, color="k", linewidth=0.8)
ax.plot(np.rad2deg([q2_at_min, q2_at_min + np.pi]), [det_min_exact] * 2, "v", color="C3",
        label=f"minimum {det_min_exact:.4f}")
ax.set_xlim(0, 360)
ax.set_xticks(np.arange(0, 361, 45))
ax.set_ylim(0, 1.1 * det.max())
ax.set_xlabel(r"$q_2$ (deg)")
ax.set_ylabel(r"$\det H(q_2)$ (kg$^2$m$^4$)")
ax.set_title("Variation of the determinant of H with $q_2$ (Table 5.1)")
ax.legend(loc="lower right")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])

write_json(snakemake.output.metrics, {
    "det_min": float(det_min_exact),
    "det_min_sampled": float(det.min()),
    "det_max": float(a1 * a2 - a2 ** 2),
    "q2_at_min_deg": float(np.rad2deg(q2_at_min)),
    "always_positive": bool(det.min() > 0),
    "inertia_constants": [a1, a2, a3, a4],
})
