"""Figure B.1: det H(q2) over q2 in [0, 2 pi] (Appendix B, (B.0.1)), from the samples of manipulator_determinant."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
with np.load(snakemake.input.samples) as data:
    q2, det = data["q2"], data["det"]
    det_min_exact, q2_at_min = float(data["det_min"]), float(data["q2_at_min"])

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
