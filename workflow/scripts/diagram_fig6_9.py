"""Figure 6.9: LFT block diagram of the RTAC augmented plant (6.4.1).

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig6_9_rtac_lft_gs
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
bounds = config["rtac"]["gs_parameter_bounds"]  # Table 6.2
fig = fig6_9_rtac_lft_gs(p1_bounds=tuple(bounds["p1"]), p2_bounds=tuple(bounds["p2"]),
                         noise=config["designs"]["rtac_gs"]["noise"])
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
