"""Linearize the RTAC at theta = theta_deg, theta_dot = 0 (section 6.2) and cache the plant."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.models import RTAC, RTACParameters
from lmicontrol.io import write_statespace

config = setup_script(snakemake)
theta_deg = config["rtac"]["open_loop_sigma"]["theta_deg"]
rtac = RTAC(RTACParameters.from_config(config["rtac"]["parameters"]))
plant = rtac.linearize(np.deg2rad(theta_deg))
write_statespace(snakemake.output.plant, plant, theta_deg=theta_deg,
                 description="RTAC linearized at theta_dot = 0; inputs [F, N], outputs [theta, z]")
