"""Figure 5.2: perturbed system with the weighting functions of the mixed-sensitivity design (5.4.1).

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig5_2_mixed_sensitivity
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = fig5_2_mixed_sensitivity(q2_deg=config["designs"]["manip_hinf"]["q2_deg"])
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
