"""RTAC gridded LPV design ``rtac_lpv`` (issue 13): problem, design and verification, frozen lower bound,
gamma against the rate bound, nonlinear runs.

Everything is read from config ``designs/<design_id>`` (default ``rtac_lpv``); the
plant, weights, noise channels, nonlinear runs and integrator are those of the
design named by its ``plant_from`` key (``rtac_gs``, section 6.4), the box that of
``rtac/gs_parameter_bounds`` (Table 6.2).  The generalized plant is
:func:`lmicontrol.cases.rtac.rtac_lft_plant` frozen exactly at each ``p`` (the LFT
is an exact realization of (6.2.3) with the weights).

Scheduling parameters ``p1 = cos theta``, ``p2 = theta_dot sin theta`` (section
6.2), so ``p1_dot = -theta_dot sin theta = -p2`` exactly (docs/assumptions.md):
a Lyapunov matrix that depends on ``p1`` only has a known derivative and ``p2``
may vary arbitrarily fast.

The scheduled controller written by the pipeline is the typed
:class:`~lmicontrol.controllers.Gridded` table of the reconstructed controller
(:func:`design`), refined until its spline interpolant keeps the closed-loop LMI at
every check point; it is the controller that is verified frozen and simulated.

Public names: :data:`SECTIONS`, :func:`problem`, :func:`options`, :func:`design`,
:func:`frozen_lower_bound`, :func:`rate_sweep`, :func:`simulate`, :func:`p1_rate`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..analysis.responses import settling_time
from ..controllers import Gridded, box_metadata
from ..errors import ConfigError, LmiControlError, VerificationError
from ..lft import ConstantFeedbackPartition
from .rtac import impulse_initial_state, lft_plant, model as rtac_model
from ..simulation import ScheduledController, simulate_closed_loop
from ..synthesis.lpv_grid import (ControllerOptions, LPVGridOptions, LPVGridProblem, LPVGridResult, PolynomialBasis,
                                  RateModel, check_certificate, check_points, frozen_lti_bound, lpv_grid_synthesis,
                                  refine_controller_table, tensor_grid, verify_frozen_controllers)
from ..weights import weight_from_spec

__all__ = ["SECTIONS", "p1_rate", "problem", "options", "design", "RTACLPVDesign", "frozen_lower_bound", "rate_sweep",
           "simulate"]

_PROBLEM = ("rtac/parameters", "rtac/gs_parameter_bounds", "designs/rtac_gs/weights", "designs/rtac_gs/noise",
            "designs/rtac_lpv/plant_from", "designs/rtac_lpv/method", "designs/rtac_lpv/rate_model",
            "designs/rtac_lpv/include_frozen", "designs/rtac_lpv/rate_bounds", "designs/rtac_lpv/bases")
_OPTIONS = ("designs/rtac_lpv/synthesis", "designs/rtac_lpv/controller", "designs/rtac_lpv/check")
#: The config sections each job of the design reads (declared by its rule).
SECTIONS = {
    "design": _PROBLEM + _OPTIONS + ("designs/rtac_lpv/table",),
    "lower_bound": _PROBLEM + ("designs/rtac_lpv/synthesis", "designs/rtac_lpv/lower_bound_grid"),
    "rate_sweep": _PROBLEM + _OPTIONS + ("designs/rtac_lpv/rate_sweep",),
    "simulation": _PROBLEM + _OPTIONS + ("designs/rtac_lpv/simulation", "designs/rtac_gs/simulations/{run}",
                                         "designs/rtac_gs/integration"),
}


def p1_rate(p):
    """Exact kinematic identity of the RTAC scheduling parameters: ``p1_dot = -p2`` (``p2_dot`` unknown, NaN)."""
    return np.array([-p[1], np.nan])


def _spec(config, design_id):
    try:
        spec = config["designs"][design_id]
    except KeyError as exc:
        raise ConfigError(f"config has no designs/{design_id}") from exc
    base = spec["plant_from"]
    if base not in config["designs"]:
        raise ConfigError(f"designs/{design_id}/plant_from names {base!r}, which is not a design")
    return spec, config["designs"][base]


def problem(config: dict, design_id: str = "rtac_lpv", rate_model: str | None = None,
            nu2: float | None = None) -> LPVGridProblem:
    """The gridded LPV problem of ``designs/<design_id>``.

    Parameters
    ----------
    config : dict
        Full configuration (``rtac/parameters``, ``rtac/gs_parameter_bounds``, the
        ``plant_from`` design's weights and noise, ``designs/<design_id>``).
    rate_model : {"identity", "bounds", "none"}, optional
        Overrides ``rate_model`` (identity: ``p1_dot = -p2``; bounds: ``|p_dot_i| <= rate_bounds``;
        none: constant ``R``, ``S``).
    nu2 : float, optional
        With ``"bounds"``: ``|p2_dot| <= nu2`` instead of ``rate_bounds/p2``.
    """
    spec, base = _spec(config, design_id)
    if spec["plant_from"] != "rtac_gs":
        raise ConfigError(f"designs/{design_id}/plant_from must be rtac_gs (the LFT plant of section 6.4), "
                          f"not {spec['plant_from']!r}")
    wn = weight_from_spec(base["weights"]["Wn"], "Wn")
    if len(wn.num) != 1 or len(wn.den) != 1:
        raise ConfigError(f"designs/{spec['plant_from']}/weights/Wn must be a static gain (section 6.4.1)")
    plant = lft_plant(config, noise=base["noise"])           # the LFT plant of designs/rtac_gs
    lft = plant.lft
    box = lft.box
    kind = rate_model or spec["rate_model"]
    if kind not in ("identity", "bounds", "none"):
        raise ConfigError(f"designs/{design_id}/rate_model must be identity, bounds or none, not {kind!r}")
    bases = spec["bases"][kind]
    R_basis = PolynomialBasis.from_degrees(box.names, bases["R"])
    S_basis = PolynomialBasis.from_degrees(box.names, bases["S"])
    rb = spec["rate_bounds"]
    if kind == "identity":
        rates = RateModel(identity=p1_rate, identity_components=(0,), include_frozen=bool(spec["include_frozen"]),
                          description="p1_dot = -p2 exactly (p1 = cos theta, p2 = theta_dot sin theta); "
                                      "p2_dot unbounded" + ("; also p_dot = 0" if spec["include_frozen"] else ""))
    elif kind == "bounds":
        nu = (float(rb["p1"]), float(rb["p2"] if nu2 is None else nu2))
        rates = RateModel(bounds=nu, description=f"|p1_dot| <= {nu[0]:g}, |p2_dot| <= {nu[1]:g}")
    else:
        rates = RateModel(description="no rate information (constant R, S)")
    A, B, C, D = (np.asarray(M, float) for M in (lft.plant.A, lft.plant.B, lft.plant.C, lft.plant.D))
    r = lft.r
    keep_in, keep_out = list(range(r, B.shape[1])), list(range(r, C.shape[0]))
    loop = list(range(r))
    partition = ConstantFeedbackPartition(A, B, C, D, loop, loop, keep_in, keep_out)    # built once

    def frozen(p):
        """Frozen generalized plant ``F_u(P, Theta(p))`` as ``(A, B, C, D)`` (exact, matrix level, (4.3.1))."""
        return partition.close(lft.theta(p))

    return LPVGridProblem(plant=frozen, box=box, nmeas=plant.nmeas, ncon=plant.ncon,
                          R_basis=R_basis, S_basis=S_basis, rates=rates)


def options(config: dict, design_id: str = "rtac_lpv") -> LPVGridOptions:
    """:class:`~lmicontrol.synthesis.lpv_grid.LPVGridOptions` from ``designs/<design_id>`` (synthesis, check, controller)."""
    spec, _ = _spec(config, design_id)
    o, chk, co = spec["synthesis"], spec["check"], spec["controller"]
    return LPVGridOptions(grid=tuple(o["grid"]), check_grid=tuple(chk["grid"]),
                          check_random=int(chk["random_points"]), seed=int(chk["seed"]),
                          max_refinements=int(o["max_refinements"]), max_added=int(o["max_added"]),
                          frequency_scale=float(o["frequency_scale"]), rs_bound=float(o["rs_bound"]),
                          gamma_backoff=float(o["gamma_backoff"]), margin_cap=float(o["margin_cap"]),
                          controller=ControllerOptions(method=co["method"], weight=float(co["weight"]),
                                                       table=tuple(co["table"]),
                                                       max_refinements=int(co["max_refinements"])))


@dataclass
class RTACLPVDesign:
    """Result of :func:`design`.

    Attributes
    ----------
    result : LPVGridResult
        Certificate, reconstructed controller and its checks.
    controller : Gridded
        The typed scheduled controller: the table of the reconstructed controller whose
        interpolant keeps the closed-loop LMI at every check point.
    problem : LPVGridProblem
    options : LPVGridOptions
    table : dict
        The table refinement: ``report`` (:class:`~lmicontrol.synthesis.lpv_grid.CertificateReport`)
        and ``history``.
    holdout : dict
        Certificate and closed-loop LMI of ``controller`` at independent seeded random points.
    frozen : dict
        :func:`~lmicontrol.synthesis.lpv_grid.verify_frozen_controllers` of ``controller`` at the frozen
        check points.
    frozen_admissible : dict or None
        The same on the admissible constant points only (``p_dot = 0`` allowed by the rate model:
        with the identity and without ``include_frozen`` only ``p2 = 0``).
    summary : dict
        The numbers for ``results/rtac_lpv/synthesis.json`` (no timings; those are in ``timings``).
    timings : dict
    """

    result: LPVGridResult
    controller: Gridded
    problem: LPVGridProblem
    options: LPVGridOptions
    table: dict
    holdout: dict
    frozen: dict
    frozen_admissible: dict | None
    summary: dict
    timings: dict


def _gridded_factory(problem: LPVGridProblem, gamma: float, design_id: str):
    """``(axes, A, B, C, D) -> Gridded`` with the metadata of the design."""
    meta = dict(feedback="u = K(p) y (positive feedback), y = [theta, z]; K(p) the spline of the node "
                         "controllers, p = [cos theta, theta_dot sin theta]",
                gamma=float(gamma), design=design_id, nmeas=int(problem.nmeas), ncon=int(problem.ncon),
                rate_model=problem.rates.description, interpolation=Gridded.INTERPOLATION,
                node_controllers="reconstructed at each node with p1_dot = -p2 (the identity)",
                **box_metadata(problem.box))

    def build(axes, A, B, C, D):
        return Gridded(axes, A, B, C, D, problem.box, metadata=dict(meta))
    return build


def design(config: dict, design_id: str = "rtac_lpv") -> RTACLPVDesign:
    """Synthesis, controller reconstruction, tabulation and verification of ``designs/<design_id>``.

    1. :func:`~lmicontrol.synthesis.lpv_grid.lpv_grid_synthesis`: certificate re-checked at the
       dense + random check points, adaptive design grid, central controller.
    2. :func:`~lmicontrol.synthesis.lpv_grid.refine_controller_table` (``table``): the typed
       :class:`~lmicontrol.controllers.Gridded` controller, its closed-loop LMI checked at the
       same points.
    3. Hold-out: certificate and closed-loop LMI of the typed controller at ``table/holdout_random``
       fresh seeded random points.
    4. Frozen closed loops of the typed controller (stability, AB13DD norm and a second method)
       at the frozen check points.

    Raises
    ------
    VerificationError
        If any of these checks fails (the design is then not written).
    """
    spec, _ = _spec(config, design_id)
    t0 = time.perf_counter()
    pb, opts = problem(config, design_id), options(config, design_id)
    result = lpv_grid_synthesis(pb, opts)
    t_syn = time.perf_counter() - t0
    tab, chk = spec["table"], spec["check"]
    controller, report, history = refine_controller_table(
        result.controller, _gridded_factory(pb, result.gamma, design_id), tab["sizes"], result.check.points,
        max_refinements=int(tab["max_refinements"]))
    t_tab = time.perf_counter() - t0 - t_syn
    hpts = check_points(pb.box, (), int(tab["holdout_random"]), int(tab["holdout_seed"]))
    hcert = check_certificate(result, hpts)
    hlmi = result.controller.closed_loop_lmi_max_eigs_of(hpts, [controller.matrices(p) for p in hpts])
    holdout = dict(points=len(hpts), certificate_ok=hcert.ok, certificate_worst_eig=hcert.worst,
                   controller_lmi_ok=bool(np.all(hlmi < 0)), controller_lmi_worst_eig=float(hlmi.max()))
    fpts = check_points(pb.box, chk["frozen_grid"], int(chk["frozen_random"]), int(chk["seed"]) + 1)
    frozen = verify_frozen_controllers(result, fpts, controller=controller)
    rates = pb.rates
    adm = np.array([rates.identity is None or rates.include_frozen or p[1] == 0 for p in fpts])
    frozen_adm = verify_frozen_controllers(result, fpts[adm], controller=controller) if adm.any() else None
    t_all = time.perf_counter() - t0
    problems = []
    if not result.check.ok:
        problems.append(f"certificate fails at {result.check.n_failed} check points (worst {result.check.worst:.3g})")
    if not report.ok:
        problems.append(f"the tabulated controller breaks the closed-loop LMI at {report.n_failed} check points "
                        f"(worst {report.worst:.3g}) after {len(history) - 1} refinements: raise table/max_refinements")
    if not (holdout["certificate_ok"] and holdout["controller_lmi_ok"]):
        problems.append(f"hold-out points fail (certificate {hcert.worst:.3g}, controller LMI {hlmi.max():.3g})")
    if not frozen["all_stable"] or frozen["n_above_gamma"]:
        problems.append(f"frozen check: all stable {frozen['all_stable']}, {frozen['n_above_gamma']} norms above gamma")
    if problems:
        raise VerificationError(f"designs/{design_id}: " + "; ".join(problems))
    cc = result.controller_check
    summary = dict(
        gamma=result.gamma, gamma_min=result.gamma_min, rate_model=rates.description,
        design_grid_points=int(len(result.design_points)), check_points=int(len(result.check.points)),
        certificate_ok=result.check.ok, certificate_worst_eig=result.check.worst,
        controller_method=result.controller.method,
        central_table=None if cc is None else result.info["controller_history"][-1]["table"],
        central_lmi_worst_eig=None if cc is None else cc.worst,
        controller_kind=controller.kind, controller_table=history[-1]["table"],
        controller_table_refinements=len(history) - 1, controller_lmi_ok=report.ok,
        controller_lmi_worst_eig=report.worst,
        holdout_points=holdout["points"], holdout_certificate_worst_eig=holdout["certificate_worst_eig"],
        holdout_controller_lmi_worst_eig=holdout["controller_lmi_worst_eig"],
        frozen_points=frozen["n_points"], frozen_all_stable=frozen["all_stable"],
        frozen_worst_norm=frozen["worst_norm"], frozen_worst_point=frozen["worst_point"],
        frozen_above_gamma=frozen["n_above_gamma"], frozen_closed_loop_lmi_worst=frozen["closed_loop_lmi_worst"],
        frozen_admissible_points=int(adm.sum()),
        frozen_admissible_worst_norm=frozen_adm["worst_norm"] if frozen_adm else None,
        frozen_admissible_all_stable=frozen_adm["all_stable"] if frozen_adm else None,
        order=controller.order, R_basis=result.info["R_basis"], S_basis=result.info["S_basis"])
    timings = dict(synthesis=t_syn, table=t_tab, total=t_all)
    return RTACLPVDesign(result=result, controller=controller, problem=pb, options=opts,
                         table=dict(report=report, history=history), holdout=holdout, frozen=frozen,
                         frozen_admissible=frozen_adm, summary=summary, timings=timings)


def frozen_lower_bound(config: dict, design_id: str = "rtac_lpv") -> dict:
    """Largest frozen LTI-optimal gamma over ``designs/<design_id>/lower_bound_grid`` (the physical limit).

    :func:`~lmicontrol.synthesis.lpv_grid.frozen_lti_bound` (``hinfsyn_lmi`` per point,
    time scaled by ``synthesis/frequency_scale``); ``bound`` is the maximum over the
    admissible constant points (``p2 = 0`` under the identity), the only points solved: a
    frozen point with ``p2 != 0`` is no trajectory, so its optimum bounds nothing.
    """
    spec, _ = _spec(config, design_id)
    pb = problem(config, design_id)
    pts = tensor_grid(pb.box, spec["lower_bound_grid"])
    return frozen_lti_bound(pb, pts, frequency_scale=float(spec["synthesis"]["frequency_scale"]),
                            admissible_only=True)


def rate_sweep(config: dict, design_id: str = "rtac_lpv", nu2_values=None) -> list:
    """``gamma`` against ``nu2`` for generic bounds ``|p1_dot| <= rate_bounds/p1``, ``|p2_dot| <= nu2``.

    Each point is a refined design on the ``rate_sweep`` grids with its ``rs_bound``
    (certificate only, no controller); an infeasible point is reported with ``gamma = inf``,
    the exception's class in ``error`` and the level up to which no margin exists in ``gamma_max``.  No timings (the records go to results).
    """
    spec, _ = _spec(config, design_id)
    sw = spec["rate_sweep"]
    nu2_values = sw["nu2"] if nu2_values is None else nu2_values
    base = options(config, design_id)
    opts = LPVGridOptions(**{**base.__dict__, "grid": tuple(sw["grid"]), "max_refinements": int(sw["max_refinements"]),
                             "check_grid": tuple(sw["check_grid"]), "check_random": int(sw["check_random"]),
                             "rs_bound": float(sw["rs_bound"]), "controller": ControllerOptions(method="explicit")})
    out = []
    for nu2 in nu2_values:
        pb = problem(config, design_id, "bounds", nu2)
        try:
            res = lpv_grid_synthesis(pb, opts)
            out.append(dict(nu2=float(nu2), gamma=res.gamma, certified=res.check.ok,
                            design_points=len(res.design_points), check_points=len(res.check.points),
                            certificate_worst_eig=res.check.worst, rate_model=pb.rates.description))
        except LmiControlError as exc:
            out.append(dict(nu2=float(nu2), gamma=float("inf"), certified=False, error=type(exc).__name__,
                            gamma_max=opts.gamma_max, rate_model=pb.rates.description))
    return out


def _soft_saturation(p, lo, hi, margin):
    """``p`` inside ``[lo, hi]``; outside ``hi + m (1 - exp(-(p - hi) / m))`` (and symmetric below): C1, bounded."""
    p = np.asarray(p, float).copy()
    up, dn = p > hi, p < lo
    p[up] = hi[up] + margin[up] * (1.0 - np.exp(-(p[up] - hi[up]) / margin[up]))
    p[dn] = lo[dn] - margin[dn] * (1.0 - np.exp(-(lo[dn] - p[dn]) / margin[dn]))
    return p


def simulate(config: dict, controller, run: str, design_id: str = "rtac_lpv", certificate=None):
    """Nonlinear RTAC run ``designs/<plant_from>/simulations/<run>`` (Figures 6.11-6.15) with the LPV controller.

    ``controller.matrices(p) -> (A_K, B_K, C_K, D_K)`` (positive feedback ``u = K y``,
    e.g. the typed :class:`~lmicontrol.controllers.Gridded` controller) is scheduled by
    the measured ``p(x) = [cos theta, theta_dot sin theta]`` as in
    ``workflow/scripts/rtac_gs_simulation.py``, passed through a C1 saturation that is the
    identity on the box and stays within ``simulation/saturation_margin`` (fraction of the
    box width) outside it: the certified controller inside, a smooth bounded continuation
    outside (a hard clip has a kink that stalls the Newton iteration; no saturation lets
    the extrapolated controller blow up far outside the box).  With ``certificate`` (the
    :class:`~lmicontrol.synthesis.lpv_grid.LPVGridController` of the design) the closed-loop
    LMI of ``controller`` is evaluated along the run (every ``simulation/lmi_stride``-th
    sample inside the box).

    Returns ``(SimulationResult, metrics)``; metrics: peaks of ``theta`` (deg), ``z`` (cm)
    and the torque, the ranges of ``p`` and the largest ``|p2_dot|`` (finite differences),
    the box exits (whether the run stayed in the box, when it first left it, the time spent
    outside, how far ``theta`` went beyond the box's ``arccos(p1_min)``), the impulse
    settling time and the worst closed-loop LMI eigenvalue.
    """
    spec, base = _spec(config, design_id)
    runspec, integ = base["simulations"][run], base["integration"]
    model = rtac_model(config)
    bounds = config["rtac"]["gs_parameter_bounds"]
    lo = np.array([bounds["p1"][0], bounds["p2"][0]], float)
    hi = np.array([bounds["p1"][1], bounds["p2"][1]], float)
    x0 = np.zeros(4)
    if runspec["disturbance"] == "sine":
        amp, om = float(runspec["amplitude"]), float(runspec["omega"])

        def disturbance(t):
            return amp * np.sin(om * t)
    elif runspec["disturbance"] == "impulse":
        x0 = impulse_initial_state(model, float(runspec["amplitude"]))

        def disturbance(t):
            return 0.0
    else:
        raise ConfigError(f"designs/{spec['plant_from']}/simulations/{run}: unknown disturbance "
                          f"{runspec['disturbance']!r} (sine or impulse)")

    margin = float(spec["simulation"]["saturation_margin"]) * (hi - lo)

    def scheduling(t, x, y):
        return _soft_saturation(model.scheduling_parameters(x), lo, hi, margin)

    def inside(t, x, y):
        p = model.scheduling_parameters(x)
        return bool(np.all(p >= lo - 1e-12) and np.all(p <= hi + 1e-12))

    result = simulate_closed_loop(
        lambda t, x, v: model.vector_field(x, v), ScheduledController(controller.matrices, scheduling, name=design_id),
        x0=x0, t_final=runspec["t_final"], output=lambda t, x: x[:2], controller_input=lambda t, y: y,
        plant_input=lambda t, u: np.array([disturbance(t), u[0]]),
        method=integ["method"], dt=integ["dt"], iteration=integ.get("iteration", "fixed-point"),
        record=lambda t, x, y: model.scheduling_parameters(x), admissible=inside)
    theta, z, torque, p = result.y[0], result.y[1], result.u[0], result.recorded
    outside = ~np.asarray(result.admissible, bool)
    dt = float(result.t[1] - result.t[0])
    theta_box_deg = float(np.rad2deg(np.arccos(lo[0])))
    peak_theta = float(np.rad2deg(np.max(np.abs(theta))))
    metrics = dict(peak_theta_deg=peak_theta, peak_z_cm=float(100 * np.max(np.abs(z))),
                   peak_torque=float(np.max(np.abs(torque))), rms_torque=float(np.sqrt(np.mean(torque ** 2))),
                   p1_range=[float(p[0].min()), float(p[0].max())], p2_range=[float(p[1].min()), float(p[1].max())],
                   max_abs_p2_dot=float(np.max(np.abs(np.gradient(p[1], result.t)))),
                   inside_design_box=bool(not outside.any()), first_violation_s=result.first_violation,
                   time_outside_box_s=float(np.sum(outside) * dt),
                   theta_box_limit_deg=theta_box_deg, theta_beyond_box_deg=max(0.0, peak_theta - theta_box_deg),
                   integrator=result.stats.method)
    if runspec["disturbance"] == "impulse":
        st = max(settling_time(result.t, theta, 0.0), settling_time(result.t, z, 0.0))
        metrics["settling_time_s"] = None if not np.isfinite(st) else float(st)
    if certificate is not None:
        stride = int(spec["simulation"]["lmi_stride"])
        idx = [i for i in range(0, result.t.size, stride) if result.admissible[i]]
        vals = certificate.closed_loop_lmi_max_eigs_of(p[:, idx].T, [controller.matrices(p[:, i]) for i in idx])
        metrics["trajectory_lmi_worst"] = float(vals.max()) if len(vals) else None
        metrics["trajectory_lmi_points"] = len(vals)
    return result, metrics
