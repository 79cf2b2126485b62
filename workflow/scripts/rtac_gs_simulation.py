"""Nonlinear RTAC with the LFT gain-scheduled controller (Figures 6.11-6.15).

The plant is the full nonlinear model (6.2.1)-(6.2.2); the controller is
scheduled by the measured p(x) = [cos theta, theta_dot sin theta] as
u = F_l(K, Theta(p)) [theta; z].  Every run records p(t) and reports whether
it stayed inside the design box of Table 6.2 (|theta| < 84.3 deg).
"""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.cases import rtac
from lmicontrol.io import read_controller, write_npz, write_json
from lmicontrol.simulation import ScheduledController, simulate_closed_loop
from lmicontrol.analysis.responses import settling_time

config = setup_script(snakemake)
design = config["designs"]["rtac_gs"]
run = design["simulations"][snakemake.wildcards.run]
integration = design["integration"]
model = rtac.model(config)
controller = read_controller(snakemake.input.controller)
box = controller.box

x0 = np.zeros(4)
if run["disturbance"] == "sine":
    def disturbance(t):
        return run["amplitude"] * np.sin(run["omega"] * t)
elif run["disturbance"] == "impulse":
    x0 = rtac.impulse_initial_state(model, run["amplitude"])

    def disturbance(t):
        return 0.0
else:
    raise ValueError(f"designs/rtac_gs/simulations: unknown disturbance {run['disturbance']!r} (sine or impulse)")

scheduled = ScheduledController(controller.matrices, scheduling=lambda t, x, y: model.scheduling_parameters(x))
result = simulate_closed_loop(
    lambda t, x, v: model.vector_field(x, v), scheduled, x0=x0, t_final=run["t_final"],
    output=lambda t, x: x[:2], controller_input=lambda t, y: y,
    plant_input=lambda t, u: np.array([disturbance(t), u[0]]),
    method=integration["method"], dt=integration["dt"], iteration=integration.get("iteration", "fixed-point"),
    record=lambda t, x, y: model.scheduling_parameters(x),
    admissible=lambda t, x, y: box.contains(model.scheduling_parameters(x), tol=1e-12))
theta, z, torque = result.y[0], result.y[1], result.u[0]
p = result.recorded
write_npz(snakemake.output.traces, t=result.t, theta=theta, z=z, torque=torque, p=p,
          disturbance=result.plant_input[0], p_lower=np.asarray(box.lower), p_upper=np.asarray(box.upper))
metrics = {
    "peak_theta_deg": float(np.rad2deg(np.max(np.abs(theta)))),
    "peak_z_cm": float(100 * np.max(np.abs(z))),
    "peak_torque": float(np.max(np.abs(torque))),
    "rms_torque": float(np.sqrt(np.mean(torque ** 2))),
    "p1_range": [float(p[0].min()), float(p[0].max())],
    "p2_range": [float(p[1].min()), float(p[1].max())],
    "inside_design_box": bool(np.all(result.admissible)),
    "first_violation_s": result.first_violation,
    "integrator": result.stats.method,
}
if run["disturbance"] == "impulse":
    metrics["settling_time_s"] = max(settling_time(result.t, theta, 0.0), settling_time(result.t, z, 0.0))
write_json(snakemake.output.metrics, metrics)
