"""Nonlinear simulation of the manipulator with an LTI controller (Figures 5.11, 5.20, 5.28-5.30).

Settings: ``designs/<design>/<section>`` of the design named by the rule (params ``design`` and
``section``, default ``nonlinear``).
"""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.cases import manipulator
from lmicontrol.io import read_controller, write_npz, write_json
from lmicontrol.simulation import LTIController, simulate_closed_loop, tracking_error
from lmicontrol.analysis.responses import settling_time

config = setup_script(snakemake)
settings = config["designs"][snakemake.params.design][getattr(snakemake.params, "section", "nonlinear")]
robot = manipulator.model(config)
controller = read_controller(snakemake.input.controller).frozen()
q0 = np.deg2rad(settings["initial_deg"])
target = np.deg2rad(settings["target_deg"])
result = simulate_closed_loop(
    lambda t, x, v: robot.vector_field(x, v), LTIController(controller),
    x0=np.concatenate([q0, np.zeros(2)]), t_final=settings["t_final"],
    output=lambda t, x: x[:2], controller_input=tracking_error(target),
    method=settings["method"], dt=settings["dt"], iteration=settings.get("iteration", "fixed-point"))
q_deg = np.rad2deg(result.y)
write_npz(snakemake.output.traces, t=result.t, q_deg=q_deg, u=result.u, x=result.x,
          initial_deg=np.asarray(settings["initial_deg"]), target_deg=np.asarray(settings["target_deg"]))
write_json(snakemake.output.metrics, {
    "final_error_deg": (q_deg[:, -1] - np.asarray(settings["target_deg"])).tolist(),
    "settling_time_s": [settling_time(result.t, q_deg[i], settings["target_deg"][i]) for i in range(2)],
    "overshoot_deg": [float(np.max((q_deg[i] - settings["target_deg"][i]) * np.sign(
        settings["target_deg"][i] - settings["initial_deg"][i]))) for i in range(2)],
    "peak_torque": float(np.max(np.abs(result.u))),
    "integrator": result.stats.method,
    "steps": int(result.stats.n_steps),
})
