"""Figure 6.4: LFT description of the RTAC augmented plant (6.3).

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig6_4_rtac_lft
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = fig6_4_rtac_lft()
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
