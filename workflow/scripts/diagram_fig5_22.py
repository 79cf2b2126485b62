"""Figure 5.22: control structure of the gain-scheduled (polytopic) design (5.4.3), from the text.

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig5_22_gain_scheduled_structure
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = fig5_22_gain_scheduled_structure(time_constant=config["manipulator"]["lpv"]["prefilter_time_constant"])
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
