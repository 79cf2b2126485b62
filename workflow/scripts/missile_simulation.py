"""Step responses of a_zv with a gain-scheduled autopilot (LFT: Figure 7.3; polytopic: missile_poly) along trajectories 1 and 2.

The plant is the parameter-dependent model of section 7.2 with Z_alpha(t),
M_alpha(t) varying along each trajectory; the controller is scheduled as
u = K(p(t)) [e; q] (F_l(K, Theta(p)) or sum alpha_i(p) K_i) with the same, measured, parameters.
"""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.cases import missile
from lmicontrol.io import read_controller, write_npz, write_json
from lmicontrol.simulation import ScheduledController, simulate_closed_loop
from lmicontrol.trajectories import repeat_last
from lmicontrol.analysis.responses import settling_time

config = setup_script(snakemake)
design = config["designs"]["missile_gs"]
settings = design["simulation"]
controller = read_controller(snakemake.input.controller)
box = controller.box
model = missile.model(config)
step = settings["reference_step"]

arrays, metrics = {}, {}
for name, trajectory in missile.trajectories(design).items():
    # p(t) = (Z_alpha, M_alpha) is read by the plant, the scheduling, record and admissible, several
    # times per step at one t: evaluated once per t (the same array is shared, never modified)
    p = repeat_last(lambda t, trajectory=trajectory: np.array(trajectory(t), float))
    result = simulate_closed_loop(
        lambda t, x, v, p=p: model.vector_field(x, v, p(t)),
        ScheduledController(controller.matrices, scheduling=lambda t, x, y, p=p: p(t)),
        x0=np.zeros(2), t_final=settings["t_final"],
        output=lambda t, x: model.C @ x,                                   # [a_zv, q]
        controller_input=lambda t, y: np.array([step - y[0], y[1]]),        # [e, q]
        method=settings["method"], dt=settings["dt"], iteration=settings.get("iteration", "fixed-point"),
        record=lambda t, x, y, p=p: p(t),
        admissible=lambda t, x, y, p=p: box.contains(p(t), tol=1e-9))
    a_zv = result.y[0]
    arrays.update({f"{name}_t": result.t, f"{name}_a_zv": a_zv, f"{name}_q": result.y[1],
                   f"{name}_delta_m": result.u[0], f"{name}_parameters": result.recorded})
    metrics[name] = {
        "settling_time_s": settling_time(result.t, a_zv, step, band=settings["settling_band"]),
        "settling_time_5pct_s": settling_time(result.t, a_zv, step, band=0.05),
        "overshoot_percent": float(100 * max(0.0, (a_zv.max() - step) / step)),
        "final_value": float(a_zv[-1]),
        "peak_fin_deflection": float(np.max(np.abs(result.u))),
        "parameters_inside_box": bool(np.all(result.admissible)),
        "integrator": result.stats.method,
    }
write_npz(snakemake.output.traces, reference_step=step, **arrays)
write_json(snakemake.output.metrics, metrics)
