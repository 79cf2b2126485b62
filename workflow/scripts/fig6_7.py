"""Figure 6.7: achieved gamma of the RTAC H-infinity design against the linearization angle theta."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.files import read_json
from lmicontrol.plotting import new_figure, save_figure

config = setup_script(snakemake)
sweep = read_json(snakemake.input.sweep)
design = read_json(snakemake.input.design)
fig, ax = new_figure()
ax.plot(sweep["theta_deg"], sweep["gamma"], "o-", markersize=3, label=r"$\gamma(\theta)$")
ax.plot([config["designs"]["rtac_hinf"]["theta_deg"]], [design["gamma"]], "s", color="C3",
        label=rf"design point, $\gamma = {design['gamma']:.3f}$")
ax.set_xlabel(r"$\theta$ (deg)")
ax.set_ylabel(r"$\gamma$")
ax.set_title(r"H$_\infty$ performance level against the linearization angle")
ax.legend(loc="best")
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
