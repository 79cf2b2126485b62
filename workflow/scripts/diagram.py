"""Block diagrams and sketches (figures of kind "diagram"), drawn by lmicontrol.diagrams.

The thesis text lost these pictures; each is drawn from the interconnection the
code builds.  The drawing options come from the config paths listed under the
figure's ``options`` in config/figures.yaml.
"""
from lmicontrol.diagrams import draw_diagram
from lmicontrol.pipeline import diagram_options, setup_script
from lmicontrol.plotting import save_figure

config = setup_script(snakemake)
fig = draw_diagram(snakemake.wildcards.tag, **diagram_options(snakemake.params.figure, config))
save_figure(fig, [snakemake.output.pdf, snakemake.output.png], dpi=config["plots"]["dpi"])
