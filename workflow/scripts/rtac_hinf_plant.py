"""Augmented plant of the RTAC H-infinity design (section 6.3) at the design angle, and the linearization there."""
from lmicontrol.cases import rtac
from lmicontrol.io import write_plant, write_statespace
from lmicontrol.pipeline import setup_script

config = setup_script(snakemake)
problem = rtac.problem(config, "rtac_hinf")
write_plant(snakemake.output.plant, problem)
write_statespace(snakemake.output.linear, problem.extras["linear"], theta_deg=problem.metadata["theta_deg"])
