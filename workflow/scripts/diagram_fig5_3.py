"""Figure 5.3: LFT description of the mixed-sensitivity problem (5.4.1).

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig5_3_lft
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = fig5_3_lft()
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
