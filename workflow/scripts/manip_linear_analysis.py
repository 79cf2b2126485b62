"""Linear closed loops of the manipulator H-infinity controller at several q2 (Figures 5.7, 5.8).

Step of the reference r = step_amplitude on both joints; records q(t) and u(t)
and the settling times (2 % band).
"""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.cases import manipulator
from lmicontrol.io import read_controller, write_npz, write_json
from lmicontrol.interconnect import feedback_loops
from lmicontrol.analysis.responses import settling_time, step_response_traces, bandwidth_crossing
from lmicontrol.plotting import sigma
from lmicontrol.analysis.norms import spectral_abscissa

config = setup_script(snakemake)
design = config["designs"]["manip_hinf"]
settings = design["analysis"]
robot = manipulator.model(config)
controller = read_controller(snakemake.input.controller).frozen()
amplitude = np.asarray(settings["step_amplitude"], float)
t = np.linspace(0.0, settings["step_horizon"], settings["step_points"])
q2_values = sorted(set(settings["q2_deg"]) | {design["q2_deg"]})

outputs, controls, per_q2 = [], [], {}
for q2 in q2_values:
    loops = feedback_loops(robot.linearize(0.0, np.deg2rad(q2)), controller)
    y = step_response_traces(loops["T"], amplitude, t)      # r -> q
    u = step_response_traces(loops["KS"], amplitude, t)     # r -> u
    outputs.append(y)
    controls.append(u)
    per_q2[f"{q2:g}"] = {
        "closed_loop_stable": bool(spectral_abscissa(loops["T"].A) < 0),
        "settling_time_s": [settling_time(t, y[i], amplitude[i]) for i in range(2)],
        "overshoot_percent": [float(100 * max(0.0, (y[i].max() - amplitude[i]) / amplitude[i])) for i in range(2)],
        "peak_control": float(np.max(np.abs(u))),
    }
write_npz(snakemake.output.traces, t=t, q2_deg=np.asarray(q2_values), outputs=np.asarray(outputs),
          controls=np.asarray(controls), amplitude=amplitude, design_q2_deg=design["q2_deg"])
design_metrics = per_q2[f"{design['q2_deg']:g}"]
# controller bandwidth: where the largest singular value of K falls through 0 dB for the last time (Figure 5.6)
omega = np.logspace(-4, 6, 2001)
controller_sigma_max = sigma(controller, omega)[:, 0]
write_json(snakemake.output.metrics, {
    "design_q2_deg": design["q2_deg"],
    "settling_time_s": max(design_metrics["settling_time_s"]),
    "overshoot_percent": max(design_metrics["overshoot_percent"]),
    "controller_bandwidth_rad_s": bandwidth_crossing(omega, controller_sigma_max, 1.0),
    "per_q2": per_q2,
})
