"""Figure 6.3: system interconnection of the RTAC H-infinity design (6.3).

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig6_3_rtac_hinf
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = fig6_3_rtac_hinf(theta_deg=config["designs"]["rtac_hinf"]["theta_deg"])
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
