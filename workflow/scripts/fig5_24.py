"""Figure 5.24: the spiral parameter trajectories used for the LPV simulation (section 5.4.3)."""
import numpy as np

from lmicontrol.cases import manipulator
from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
lpv = config["manipulator"]["lpv"]
spiral = lpv["spiral"]
t = np.linspace(0.0, spiral["t_final"], 2001)
p = manipulator.spiral(t, spiral)
bounds = [lpv["parameter_bounds"][name] for name in ("p1", "p2", "p3")]
fig = new_figure(figsize=(10.0, 4.4))[0]
fig.clf()
ax3 = fig.add_subplot(1, 2, 1, projection="3d")
ax3.plot(p[:, 0], p[:, 1], p[:, 2], color="C0", linewidth=1.0)
ax3.set_xlabel("$p_1$")
ax3.set_ylabel("$p_2$")
ax3.set_zlabel("$p_3$")
ax3.set_xlim(bounds[0])
ax3.set_ylim(bounds[1])
ax3.set_zlim(bounds[2])
ax3.set_title("Spiral in the box of Table 5.2")
ax3.set_box_aspect(None, zoom=0.82)      # keep the z label inside the left half
ax = fig.add_subplot(1, 2, 2)
for j, style in zip(range(3), ("-", "-", "--")):    # p1 / 1.2 and p3 / 6 coincide (both cos): p3 dashed
    ax.plot(t, p[:, j] / bounds[j][1], color=f"C{j}", linestyle=style, label=rf"$p_{j + 1} / {bounds[j][1]:g}$")
ax.axhline(1.0, color="k", linewidth=0.8, linestyle="--")
ax.axhline(-1.0, color="k", linewidth=0.8, linestyle="--", label="box of Table 5.2")
ax.set_xlabel("Time (s)")
ax.set_ylabel("Parameter / bound")
ax.set_ylim(-1.15, 1.15)
ax.legend(loc="upper right")
ax.set_title(rf"$p = a\,e^{{-{spiral['decay']:g}t}}(\cos, \sin, \cos)({spiral['omega']:g}t)$")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
