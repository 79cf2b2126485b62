"""Extra figure (issue 11): robust-stability and robust-performance mu of the mu controller for three
uncertainty structures -- all blocks full complex (the thesis), real repeated delta1 I2, delta2 I2 (mixed
mu) and the exact set delta = (cos q2, sin q2) (peak of the q2 sweep, Figures 5.17-5.18)."""
import numpy as np

from lmicontrol.files import read_json
from lmicontrol.pipeline import setup_script
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
sweep = read_json(snakemake.input.sweep)
with np.load(snakemake.input.complex_curves) as c, np.load(snakemake.input.structures) as m:
    w = c["omega"]
    curves = {k: (c[f"{k}_thesis_upper"], c[f"{k}_thesis_lower"], m[f"{k}_real_upper"], m[f"{k}_real_lower"])
              for k in ("rs", "rp")}
exact = {"rs": float(np.max(sweep["rs_peak"])), "rp": float(np.max(sweep["rp_peak"]))}
fig, axes = new_figure(2, 1, figsize=(6.4, 7.0), sharex=True)
for ax, key, title in zip(axes, ("rs", "rp"), ("Robust stability μ", "Robust performance μ")):
    up_c, lo_c, up_m, lo_m = curves[key]
    ax.semilogx(w, up_c, "C0-", label="all blocks complex (thesis): upper")
    ax.semilogx(w, lo_c, "C0:", label="all blocks complex: lower")
    ax.semilogx(w, up_m, "C3-", label="δ₁ I₂, δ₂ I₂ real (mixed μ): upper")
    ax.semilogx(w, lo_m, "C3:", label="mixed μ: lower")
    ax.axhline(exact[key], color="k", linestyle="--", linewidth=1.0,
               label=f"exact δ = (cos q₂, sin q₂): peak {exact[key]:.3f}")
    ax.set_ylabel("μ")
    ax.set_title(title)
    ax.set_ylim(bottom=0.0)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=7)
axes[-1].set_xlabel("Frequency (rad/s)")
axes[-1].set_xlim(w[0], w[-1])
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
