"""Figure 5.1: two-link manipulator sketch (section 5.1, Table 5.1).

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig5_1_manipulator
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = fig5_1_manipulator(delta_e_deg=config["manipulator"]["parameters"]["delta_e_deg"])
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
