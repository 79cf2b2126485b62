"""RTAC gridded LPV design ``rtac_lpv`` (issue 13) and its measurements.

The functions :func:`rtac_lpv_problem`, :func:`rtac_lpv_design`,
:func:`rtac_lpv_rate_sweep`, :func:`rtac_frozen_lower_bound` and
:func:`rtac_lpv_simulation` are the RTAC-specific part (to be moved into
``lmicontrol/cases/rtac.py``); the library part is
:mod:`lmicontrol.synthesis.lpv_grid`.

Plant: the ``rtac_gs`` generalized plant (weights ``W3``, ``Wn``, noise channels
of ``designs/rtac_gs``, box of ``rtac/gs_parameter_bounds``, Table 6.2), built by
:func:`lmicontrol.lpv_plants.rtac_lft_plant` and frozen exactly at each ``p``
(the LFT is an exact realization of (6.2.3) with the weights).  Scheduling
parameters ``p1 = cos theta``, ``p2 = theta_dot sin theta`` (section 6.2), so
``p1_dot = -theta_dot sin theta = -p2`` exactly: a Lyapunov matrix depending on
``p1`` only has a known derivative and ``p2`` may vary arbitrarily fast.

Usage::

    PYTHONPATH=src OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python benchmarks/bench_rtac_lpv.py design
    ... bench_rtac_lpv.py rates        # gamma vs nu2 (generic bounds)
    ... bench_rtac_lpv.py lower        # frozen LTI optimum over the grid
    ... bench_rtac_lpv.py simulate     # impulse run of Figures 6.14-6.15 with the LPV controller
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
import control

from lmicontrol.case_studies import design_weights, rtac
from lmicontrol.config import load_config
from lmicontrol.errors import ConfigError, LmiControlError
from lmicontrol.lft import close_constant_feedback
from lmicontrol.lpv_plants import rtac_lft_plant
from lmicontrol.models import RTACParameters
from lmicontrol.synthesis.lpv_grid import (LPVGridOptions, LPVGridProblem, PolynomialBasis, RateModel,
                                           check_certificate, check_points, frozen_lti_bound, lpv_grid_synthesis,
                                           tensor_grid,
                                           verify_frozen_controllers)

ROOT = Path(__file__).resolve().parents[1]


def rtac_p1_rate(p):
    """Exact kinematic identity of the RTAC scheduling parameters: ``p1_dot = -p2`` (``p2_dot`` unknown)."""
    return np.array([-p[1], np.nan])


def rtac_lpv_problem(config: dict, rate_model: str | None = None, nu2: float | None = None):
    """The ``rtac_lpv`` gridded LPV problem: ``(LPVGridProblem, LPVGridOptions, lft_plant)``.

    Parameters
    ----------
    config : dict
        Full configuration; reads ``rtac/parameters``, ``rtac/gs_parameter_bounds``,
        ``designs/rtac_gs`` (weights, noise) and ``designs/rtac_lpv``.
    rate_model : {"identity", "bounds", "none"}, optional
        Overrides ``designs/rtac_lpv/rate_model``.
    nu2 : float, optional
        With ``"bounds"``: ``|p2_dot| <= nu2`` (default ``designs/rtac_lpv/rate_bounds``).
    """
    gs = config["designs"]["rtac_gs"]
    spec = config["designs"]["rtac_lpv"]
    bounds = config["rtac"]["gs_parameter_bounds"]
    weights = design_weights(config, "rtac_gs")
    w3_inverse, wn = weights["W3"].inverse(), weights["Wn"]
    if len(wn.num) != 1 or len(wn.den) != 1:
        raise ConfigError("designs/rtac_gs/weights/Wn must be a static gain (section 6.4.1)")
    design = rtac_lft_plant(RTACParameters.from_config(config["rtac"]["parameters"]),
                            p1_bounds=bounds["p1"], p2_bounds=bounds["p2"],
                            w3_inverse_num=list(w3_inverse.num), w3_inverse_den=list(w3_inverse.den),
                            wn_inverse=wn.den[0] / wn.num[0], noise=gs["noise"])
    lft = design.lft
    box = lft.box
    kind = rate_model or spec["rate_model"]
    rb = spec["rate_bounds"]
    basis_key = {"identity": "identity", "bounds": "bounds", "none": "none"}[kind]
    bases = spec["bases"][basis_key]
    R_basis = PolynomialBasis.from_degrees(box.names, bases["R"])
    S_basis = PolynomialBasis.from_degrees(box.names, bases["S"])
    if kind == "identity":
        rates = RateModel(identity=rtac_p1_rate, identity_components=(0,),
                          include_frozen=bool(spec["include_frozen"]),
                          description="p1_dot = -p2 exactly (p1 = cos theta, p2 = theta_dot sin theta); "
                                      "p2_dot unbounded")
    elif kind == "bounds":
        nu = (float(rb["p1"]), float(rb["p2"] if nu2 is None else nu2))
        rates = RateModel(bounds=nu, description=f"|p1_dot| <= {nu[0]:g}, |p2_dot| <= {nu[1]:g}")
    elif kind == "none":
        rates = RateModel(description="no rate information (constant R, S)")
    else:
        raise ConfigError(f"designs/rtac_lpv/rate_model must be identity, bounds or none, not {kind!r}")
    A, B, C, D = control.ssdata(lft.plant)
    r = lft.r
    keep_in, keep_out = list(range(r, B.shape[1])), list(range(r, C.shape[0]))

    def frozen(p):
        """Frozen generalized plant ``F_u(P, Theta(p))`` as ``(A, B, C, D)`` (exact, matrix level)."""
        return close_constant_feedback(A, B, C, D, list(range(r)), list(range(r)), lft.theta(p), keep_in, keep_out)

    problem = LPVGridProblem(plant=frozen, box=box, nmeas=design.nmeas, ncon=design.ncon,
                             R_basis=R_basis, S_basis=S_basis, rates=rates)
    o = spec["synthesis"]
    opts = LPVGridOptions(grid=tuple(o["grid"]), check_grid=tuple(spec["check"]["grid"]),
                          check_random=int(spec["check"]["random_points"]), seed=int(spec["check"]["seed"]),
                          max_refinements=int(o["max_refinements"]), max_added=int(o["max_added"]),
                          frequency_scale=float(o["frequency_scale"]), rs_bound=float(o["rs_bound"]),
                          gamma_backoff=float(o["gamma_backoff"]), margin_cap=float(o["margin_cap"]))
    return problem, opts, lft


def rtac_lpv_design(config: dict) -> dict:
    """Synthesis, reconstruction and verification of ``rtac_lpv``.

    Returns a dict with ``result`` (:class:`~lmicontrol.synthesis.lpv_grid.LPVGridResult`),
    ``frozen`` (the :func:`verify_frozen_controllers` dict on the frozen check
    points), ``problem``, ``options`` and ``summary`` (the numbers for
    ``results/summary.json``).
    """
    t0 = time.perf_counter()
    problem, opts, lft = rtac_lpv_problem(config)
    result = lpv_grid_synthesis(problem, opts)
    t_syn = time.perf_counter() - t0
    spec = config["designs"]["rtac_lpv"]["check"]
    fpts = check_points(problem.box, spec["frozen_grid"], int(spec["frozen_random"]), int(spec["seed"]) + 1)
    frozen = verify_frozen_controllers(result, fpts)
    # constant trajectories (p_dot = 0) are admissible only where the identity gives p1_dot = 0, i.e. p2 = 0
    adm = np.array([problem.rates.identity is None or problem.rates.include_frozen or p[1] == 0 for p in fpts])
    frozen_adm = verify_frozen_controllers(result, fpts[adm]) if adm.any() else None
    t_all = time.perf_counter() - t0
    summary = dict(gamma=result.gamma, gamma_min=result.gamma_min, rate_model=problem.rates.description,
                   design_grid_points=int(len(result.design_points)), check_points=int(len(result.check.points)),
                   certificate_ok=result.check.ok, certificate_worst_eig=result.check.worst,
                   frozen_points=frozen["n_points"], frozen_all_stable=frozen["all_stable"],
                   frozen_worst_norm=frozen["worst_norm"], frozen_above_gamma=frozen["n_above_gamma"],
                   frozen_closed_loop_lmi_worst=frozen["closed_loop_lmi_worst"],
                   frozen_admissible_points=int(adm.sum()),
                   frozen_admissible_worst_norm=frozen_adm["worst_norm"] if frozen_adm else None,
                   frozen_admissible_all_stable=frozen_adm["all_stable"] if frozen_adm else None,
                   order=result.controller.order, R_basis=result.info["R_basis"], S_basis=result.info["S_basis"],
                   time_synthesis=t_syn, time_total=t_all,
                   refinements=[{k: v for k, v in h.items() if k != "status"} for h in result.history])
    return dict(result=result, frozen=frozen, problem=problem, options=opts, summary=summary, lft=lft)


def rtac_lpv_rate_sweep(config: dict, nu2_values=None) -> list:
    """``gamma`` against ``nu2`` for generic bounds ``|p1_dot| <= nu1``, ``|p2_dot| <= nu2`` (figure ``extra_rtac_lpv_rates``).

    Each point is a full refined design on ``designs/rtac_lpv/rate_sweep`` grids; an infeasible
    point is reported with ``gamma = inf``.
    """
    spec = config["designs"]["rtac_lpv"]["rate_sweep"]
    nu2_values = spec["nu2"] if nu2_values is None else nu2_values
    out = []
    for nu2 in nu2_values:
        problem, opts, _ = rtac_lpv_problem(config, "bounds", nu2)
        opts = LPVGridOptions(**{**opts.__dict__, "grid": tuple(spec["grid"]),
                                 "max_refinements": int(spec["max_refinements"]),
                                 "check_grid": tuple(spec["check_grid"]),
                                 "check_random": int(spec["check_random"])})
        t0 = time.perf_counter()
        try:
            res = lpv_grid_synthesis(problem, opts)
            out.append(dict(nu2=float(nu2), gamma=res.gamma, certified=res.check.ok,
                            design_points=len(res.design_points), check_points=len(res.check.points),
                            time=time.perf_counter() - t0))
        except LmiControlError as exc:
            out.append(dict(nu2=float(nu2), gamma=float("inf"), certified=False, error=type(exc).__name__,
                            time=time.perf_counter() - t0))
    return out


def rtac_lpv_simulation(config: dict, controller, run: str, tol: float = 1e-8) -> dict:
    """Nonlinear RTAC run ``designs/rtac_gs/simulations/<run>`` (Figures 6.11-6.15) with the LPV controller.

    ``controller`` has ``matrices(p) -> (A_K, B_K, C_K, D_K)`` (an
    :class:`~lmicontrol.synthesis.lpv_grid.LPVGridController` or its
    :meth:`tabulate` table); it is scheduled by the measured
    ``p(x) = [cos theta, theta_dot sin theta]`` as in ``workflow/scripts/rtac_gs_simulation.py``.
    ``tol`` is the absolute Newton tolerance of the trapezoidal rule (the controller states of this
    high-gain controller are large: 1e-8 is not reached at t = 0.006 s).  Returns ``(result, metrics)``.
    """
    from lmicontrol.analysis.responses import settling_time
    from lmicontrol.simulation import ScheduledController, simulate_closed_loop
    gs = config["designs"]["rtac_gs"]
    spec, integ = gs["simulations"][run], gs["integration"]
    model = rtac(config)
    bounds = config["rtac"]["gs_parameter_bounds"]
    lo, hi = np.array([bounds["p1"][0], bounds["p2"][0]]), np.array([bounds["p1"][1], bounds["p2"][1]])
    x0 = np.zeros(4)
    if spec["disturbance"] == "sine":
        def disturbance(t):
            return spec["amplitude"] * np.sin(spec["omega"] * t)
    elif spec["disturbance"] == "impulse":
        E, _, _ = model.descriptor_matrices(np.cos(x0[0]), 0.0)
        x0[2:] = np.linalg.solve(E[2:, 2:], [0.0, spec["amplitude"]])

        def disturbance(t):
            return 0.0
    else:
        raise ConfigError(f"unknown disturbance {spec['disturbance']!r}")
    scheduled = ScheduledController(controller.matrices, lambda t, x, y: model.scheduling_parameters(x),
                                    name="rtac_lpv")
    result = simulate_closed_loop(
        lambda t, x, v: model.vector_field(x, v), scheduled, x0=x0, t_final=spec["t_final"],
        output=lambda t, x: x[:2], controller_input=lambda t, y: y,
        plant_input=lambda t, u: np.array([disturbance(t), u[0]]),
        method=integ["method"], dt=integ["dt"], iteration=integ.get("iteration", "fixed-point"), tol=tol,
        record=lambda t, x, y: model.scheduling_parameters(x),
        admissible=lambda t, x, y: bool(np.all(model.scheduling_parameters(x) >= lo - 1e-12)
                                        and np.all(model.scheduling_parameters(x) <= hi + 1e-12)))
    theta, z, torque, p = result.y[0], result.y[1], result.u[0], result.recorded
    metrics = dict(peak_theta_deg=float(np.rad2deg(np.max(np.abs(theta)))), peak_z_cm=float(100 * np.max(np.abs(z))),
                   peak_torque=float(np.max(np.abs(torque))), p1_range=[float(p[0].min()), float(p[0].max())],
                   p2_range=[float(p[1].min()), float(p[1].max())],
                   p2_rate_max=float(np.max(np.abs(np.diff(p[1]) / np.diff(result.t)))),
                   inside_design_box=bool(np.all(result.admissible)))
    if spec["disturbance"] == "impulse":
        metrics["settling_time_s"] = max(settling_time(result.t, theta, 0.0), settling_time(result.t, z, 0.0))
    return result, metrics


def _main(argv):
    config = load_config(ROOT / "config" / "config.yaml")
    what = argv[1] if len(argv) > 1 else "design"
    if what == "design":
        d = rtac_lpv_design(config)
        print(json.dumps(d["summary"], indent=1, default=float))
    elif what == "rates":
        for row in rtac_lpv_rate_sweep(config):
            print(json.dumps(row, default=float))
    elif what == "simulate":
        d = rtac_lpv_design(config)
        table_sizes = config["designs"]["rtac_lpv"]["simulation_table"]
        t0 = time.perf_counter()
        table = d["result"].controller.tabulate(table_sizes)
        t_tab = time.perf_counter() - t0
        K = d["result"].controller
        rng = np.random.default_rng(3)
        pts = d["problem"].box.denormalize(d["problem"].box.sample_normalized(500, rng))
        worst = max(K.closed_loop_lmi_max_eig_of(p, table.matrices(p)) for p in pts)
        print(json.dumps(dict(gamma=d["result"].gamma, table=table_sizes, time_table=t_tab,
                              table_closed_loop_lmi_worst_500_random=worst), default=float))
        for run in argv[2:] or ["impulse"]:
            t0 = time.perf_counter()
            _, metrics = rtac_lpv_simulation(config, table, run)
            print(run, json.dumps(dict(metrics, time=time.perf_counter() - t0), default=float))
    elif what == "lower":
        problem, opts, _ = rtac_lpv_problem(config)
        spec = config["designs"]["rtac_lpv"]["lower_bound_grid"]
        pts = tensor_grid(problem.box, spec)
        t0 = time.perf_counter()
        lb = frozen_lti_bound(problem, pts, frequency_scale=opts.frequency_scale)
        print(json.dumps(dict(bound=lb["bound"], argmax=lb["argmax"], bound_all=lb["bound_all"],
                              failures=lb["failures"], time=time.perf_counter() - t0), default=float))
        g = lb["gamma_lmi"].reshape(spec)
        print(np.array2string(g, precision=3, max_line_width=200))
    else:
        raise SystemExit(f"unknown command {what!r}")


if __name__ == "__main__":
    _main(sys.argv)
