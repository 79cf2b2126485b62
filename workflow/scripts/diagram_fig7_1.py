"""Figure 7.1: missile control autopilot (7.3.1).

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig7_1_missile_autopilot
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
bounds = config["missile"]["parameter_bounds"]  # section 7.2
fig = fig7_1_missile_autopilot(z_alpha_bounds=tuple(bounds["Z_alpha"]), m_alpha_bounds=tuple(bounds["M_alpha"]))
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
