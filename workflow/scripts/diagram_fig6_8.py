"""Figure 6.8: gain-scheduled control of the RTAC (6.4.1).

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig6_8_rtac_gain_scheduled
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = fig6_8_rtac_gain_scheduled(noise=config["designs"]["rtac_gs"]["noise"])
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
