"""Figure 5.23: augmented plant interconnection of the gain-scheduled design (5.4.3), from the text.

A diagram (the thesis text lost the picture), drawn by lmicontrol.diagrams.
"""
from lmicontrol.pipeline import setup_script
from lmicontrol.diagrams import fig5_23_augmented_plant
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
lpv = config["manipulator"]["lpv"]
bounds = tuple(max(abs(v) for v in lpv["parameter_bounds"][name]) for name in ("p1", "p2", "p3"))  # Table 5.2
fig = fig5_23_augmented_plant(time_constant=lpv["prefilter_time_constant"], bounds=bounds)
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
