"""Linearize the RTAC at theta = open_loop_sigma/theta_deg, theta_dot = 0 (section 6.2) and cache the plant."""
from lmicontrol.cases import rtac
from lmicontrol.io import write_statespace
from lmicontrol.pipeline import setup_script

config = setup_script(snakemake)
write_statespace(snakemake.output.plant, rtac.open_loop_plant(config),
                 theta_deg=config["rtac"]["open_loop_sigma"]["theta_deg"],
                 description="RTAC linearized at theta_dot = 0; inputs [F, N], outputs [theta, z]")
