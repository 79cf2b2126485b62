"""Impulse response of the RTAC H-infinity closed loop, d = unit impulse on F (Figure 6.6)."""
import numpy as np
import control

from lmicontrol.pipeline import setup_script
from lmicontrol.io import read_controller, read_statespace, write_npz, write_json
from lmicontrol.interconnect import disturbance_closed_loop
from lmicontrol.analysis.responses import settling_time

config = setup_script(snakemake)
settings = config["designs"]["rtac_hinf"]["analysis"]
linear, _ = read_statespace(snakemake.input.linear)
controller = read_controller(snakemake.input.controller).frozen()
loop = disturbance_closed_loop(linear, controller, n_disturbance=1)   # d -> [theta, z, N]
t = np.linspace(0.0, settings["impulse_horizon"], settings["impulse_points"])
response = control.impulse_response(loop, T=t)
y = np.squeeze(response.outputs)
write_npz(snakemake.output.traces, t=t, theta=y[0], z=y[1], torque=y[2])
write_json(snakemake.output.metrics, {
    "settling_time_s": max(settling_time(t, y[0], 0.0), settling_time(t, y[1], 0.0)),
    "peak_theta_rad": float(np.max(np.abs(y[0]))),
    "peak_z_m": float(np.max(np.abs(y[1]))),
    "peak_torque": float(np.max(np.abs(y[2]))),
})
