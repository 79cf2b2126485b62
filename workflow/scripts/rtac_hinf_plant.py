"""Augmented plant of the RTAC H-infinity design (section 6.3) at the design angle."""
from lmicontrol.pipeline import setup_script
from lmicontrol.case_studies import rtac_hinf_problem
from lmicontrol.io import write_statespace

config = setup_script(snakemake)
theta_deg = snakemake.params.theta_deg
linear, plant, sizes = rtac_hinf_problem(config, theta_deg)
write_statespace(snakemake.output.plant, plant, **sizes, theta_deg=theta_deg,
                 description="inputs [d = F, u = N], outputs [W2 u, W3 theta, W3 z, theta, z]")
write_statespace(snakemake.output.linear, linear, theta_deg=theta_deg)
