"""Figure 5.21: pre-filtering of the control signal, (5.4.18)-(5.4.20).

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig5_21_prefilter
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = fig5_21_prefilter(time_constant=config["manipulator"]["lpv"]["prefilter_time_constant"])
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
