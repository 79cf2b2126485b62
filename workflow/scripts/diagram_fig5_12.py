"""Figure 5.12: perturbed system with multiplicative uncertainty for mu-synthesis (5.4.2), from the text.

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig5_12_mu_synthesis
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = fig5_12_mu_synthesis()
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
