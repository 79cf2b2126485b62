"""Augmented plant of the mixed-sensitivity design of section 5.4.1 and its design-point linearization."""
from lmicontrol.cases import manipulator
from lmicontrol.io import write_plant, write_statespace
from lmicontrol.pipeline import setup_script

config = setup_script(snakemake)
problem = manipulator.problem(config, "manip_hinf")
write_plant(snakemake.output.plant, problem)
write_statespace(snakemake.output.linear, problem.extras["linear"], q2_deg=problem.metadata["q2_deg"])
