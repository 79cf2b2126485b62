"""Figure 6.1: rotational actuator to control a translational oscillator (section 6.2), a sketch.

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig6_1_rtac
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = fig6_1_rtac()
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
