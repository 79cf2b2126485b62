"""Simulations of the polytopic gain-scheduled manipulator loop (Figures 5.25, 5.26, extra_manip_lpv_exact).

mode "lpv_step": the linear parameter-varying loop (5.4.20) with p(t) on the
spiral of Figure 5.24 and a small step (pdsimul in the thesis); mode
"nonlinear": the nonlinear manipulator plus the pre-filter, scheduled by the
measured p(x) of section 5.4.3.  The controller K(s) = sum alpha_i(s) K_i is
fed the measurement it was designed for (controller metadata, e.g. [e; q_dot])
and evaluated at s = p (corner cover) or s = theta(p) (exact cover of the
stored plant); p outside Table 5.2's box is projected onto it, and the
excursion (time outside, first exit) is reported.
"""
import sys
import time

import numpy as np

from lmicontrol.analysis.responses import settling_time
from lmicontrol.cases import manipulator
from lmicontrol.io import read_affine_system, read_controller, write_json, write_npz
from lmicontrol.models.manipulator import TwoLinkManipulator
from lmicontrol.pipeline import setup_script
from lmicontrol.simulation import ScheduledController, simulate_closed_loop
from lmicontrol.synthesis.polytopic import exact_descriptor_cover
from lmicontrol.trajectories import repeat_last

config = setup_script(snakemake)
mode = snakemake.wildcards.run
settings = config["designs"]["manip_lpv"][mode]
lpv = config["manipulator"]["lpv"]
robot = manipulator.model(config)
T = lpv["prefilter_time_constant"]
prefiltered = TwoLinkManipulator.prefiltered_quasi_lpv(robot.quasi_lpv_matrices(), T)
controller = read_controller(snakemake.input.controller)
system, meta = read_affine_system(snakemake.input.plant)
pbox = system.box                                   # Table 5.2 (physical p)
lo, hi = np.asarray(pbox.lower), np.asarray(pbox.upper)
if meta.get("cover", "corners") == "exact":
    to_scheduling = exact_descriptor_cover(system, meta["nmeas"], meta["ncon"], meta["exact_coordinates"]).scheduling
else:
    def to_scheduling(p):
        return p


def matrices(p):
    # the controller is defined on Table 5.2's box only: p is projected onto it (excursions reported below)
    return controller.matrices(to_scheduling(np.clip(np.asarray(p, float), lo, hi)))


start = time.perf_counter()
if mode == "lpv_step":
    # p(t) on the spiral, read by the plant, the scheduling, record and admissible at the same t
    spiral = repeat_last(lambda t: manipulator.spiral(t, lpv["spiral"]))

    def schedule(t, x):
        return spiral(t)

    q0 = np.zeros(2)
    target = np.asarray(settings["step_amplitude"], float)
    result = simulate_closed_loop(
        lambda t, x, u: TwoLinkManipulator.prefiltered_lpv_vector_field(prefiltered, x, u, schedule(t, x)),
        ScheduledController(matrices, lambda t, x, y: schedule(t, x), name="polytopic K(p)"),
        x0=np.zeros(6), t_final=settings["t_final"], output=lambda t, x: x,
        controller_input=manipulator.controller_input(meta["measurement"], target), method=settings["method"],
        dt=settings["dt"], iteration=settings.get("iteration", "fixed-point"), record=lambda t, x, y: schedule(t, x),
        admissible=lambda t, x, y: bool(np.all((schedule(t, x) >= lo) & (schedule(t, x) <= hi))))
else:
    q0 = np.deg2rad(settings["initial_deg"])
    target = np.deg2rad(settings["target_deg"])
    result = manipulator.lpv_nonlinear_run(robot, T, matrices, meta["measurement"], settings, pbox)
wall = time.perf_counter() - start
p = np.asarray(result.recorded)           # (3, len(t)), like result.y
scale = 1.0 if mode == "lpv_step" else 180.0 / np.pi
q = result.y[:2] * scale
goal, start_q = target * scale, q0 * scale
write_npz(snakemake.output.traces, t=result.t, q=q, u=result.u, p=p, x=result.x, target=goal, initial=start_q,
          box_lower=lo, box_upper=hi, unit=np.array("rad" if mode == "lpv_step" else "deg"))
outside = ~np.asarray(result.admissible, bool)
dt_out = float(result.t[1] - result.t[0])
print(f"{snakemake.wildcards.design} {mode}: {result.stats.method}, {result.stats.n_steps} steps, {wall:.2f} s wall",
      file=sys.stderr)
write_json(snakemake.output.metrics, {
    "final_error": (q[:, -1] - goal).tolist(),
    "settling_time_s": [settling_time(result.t, q[i], goal[i]) for i in range(2)],
    "overshoot_percent": [float(100 * np.max((q[i] - goal[i]) * np.sign(goal[i] - start_q[i]))
                                / abs(goal[i] - start_q[i])) for i in range(2)],
    "peak_torque": float(np.max(np.abs(result.u))),
    "inside_design_box": bool(not outside.any()),
    "time_outside_box_s": float(np.sum(outside) * dt_out),
    "first_exit_s": float(result.t[np.argmax(outside)]) if outside.any() else None,
    "p_peak": np.max(np.abs(p), axis=1).tolist(),
    "integrator": result.stats.method if mode == "nonlinear" else f"{settings['method']}/"
                                                                   f"{settings.get('iteration', 'fixed-point')}",
    "unit": "rad" if mode == "lpv_step" else "deg",
})
