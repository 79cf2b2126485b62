"""Polytopic missile autopilot ``missile_poly``: the thesis's comparison of its LFT design with reference [3].

Chapter 7 designs the pitch autopilot with LFT gain scheduling (``missile_gs``)
and compares it with the polytopic design of its reference [3] (Apkarian,
Gahinet & Becker 1995, whose missile demo the LMI toolbox ships).  Here the
polytopic kernel of section 4.2 (:func:`~lmicontrol.synthesis.polytopic.polytopic_hinf`)
is applied to the *same* interconnection and weights as ``missile_gs``
((7.3.1)-(7.3.3): ``w = r``, ``z = [W1 e; W2 delta_m]``, ``y = [e; q]``,
``u = delta_m``) on the parameter box of section 7.2.  The missile model is
affine in ``(Z_alpha, M_alpha)`` (only ``A`` depends on them), so the 4 corner
plants are an exact polytopic model (no descriptor issue as for the manipulator)
and the synthesis certificate proves quadratic H-infinity performance for
arbitrarily fast ``(Z_alpha(t), M_alpha(t))`` in the box.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import control

from ..errors import ConfigError
from ..lft import AffineParameterDependentSystem, ParameterBox
from ..models.missile import MissileModel
from ..weights import Weight, weight_from_spec
from ..analysis.verify import verify_controller
from ..synthesis.polytopic import (PolytopicHinfResult, PolytopicPlant, box_corners,
                                   polytopic_coordinates, polytopic_hinf, polytopic_plant_from_affine)

__all__ = ["MissilePolyOptions", "MissilePolyProblem", "MissilePolyDesign", "missile_polytopic_plant",
           "missile_poly_problem", "missile_poly_design", "missile_poly_frozen_check",
           "missile_poly_controller_matrices", "missile_poly_simulation"]


def missile_polytopic_plant(model: MissileModel, W1: Weight, W2: Weight, balance_weights: bool = True):
    """Affine generalized plant of the missile autopilot (7.3.1) over the box of section 7.2.

    States ``[alpha, q, x_W1, x_W2]``; inputs ``[r, delta_m]``; outputs
    ``[z1 = W1 e, z2 = W2 delta_m, e = r - a_zv, q]`` with ``a_zv = -alpha``;
    the interconnection of :func:`lmicontrol.lpv_plants.missile_lft_plant`
    (reading of the missing Figure 7.1) without the theta-channels.  The plant
    is affine in ``A(Z_alpha, M_alpha) = A0 + Z_alpha A_Z + M_alpha A_M``, hence
    ``S(p) = S0 + Z S_Z + M S_M`` exactly.

    Parameters
    ----------
    model : MissileModel
        Model and parameter ranges.
    W1, W2 : Weight
        (7.3.2), (7.3.3); must be proper.
    balance_weights : bool
        Balanced weight realizations (W2 spans 3e-3 to 1e4 rad/s; its companion
        form has entries up to 1e10).

    Returns
    -------
    (AffineParameterDependentSystem, nmeas, ncon)
    """
    for W in (W1, W2):
        if not W.is_proper:
            raise ConfigError(f"missile_polytopic_plant: weight {W.name} must be proper")
    mats = model.affine_matrices()
    a1, b1, c1, d1 = control.ssdata(W1.ss(balanced=balance_weights))
    a2, b2, c2, d2 = control.ssdata(W2.ss(balanced=balance_weights))
    ng, n1, n2 = 2, a1.shape[0], a2.shape[0]
    n = ng + n1 + n2
    ncol = n + 2                                        # columns [x_G, x_W1, x_W2, r, delta_m]

    def row(k=1):
        return np.zeros((k, ncol))

    x_g = row(ng); x_g[:, :ng] = np.eye(ng)
    x_w1 = row(n1); x_w1[:, ng:ng + n1] = np.eye(n1)
    x_w2 = row(n2); x_w2[:, ng + n1:n] = np.eye(n2)
    r = row(); r[0, n] = 1.0
    u = row(); u[0, n + 1] = 1.0
    a_zv = mats["C"][0:1] @ x_g
    q = mats["C"][1:2] @ x_g
    e = r - a_zv

    def system_matrix(A):
        dyn = np.vstack([A @ x_g + mats["B"] @ u, a1 @ x_w1 + b1 @ e, a2 @ x_w2 + b2 @ u])
        out = np.vstack([c1 @ x_w1 + d1 @ e, c2 @ x_w2 + d2 @ u, e, q])
        return np.vstack([dyn, out])

    S0 = system_matrix(mats["A0"])
    terms = [system_matrix(mats["A0"] + mats["A_Z"]) - S0, system_matrix(mats["A0"] + mats["A_M"]) - S0]
    box = ParameterBox(("Z_alpha", "M_alpha"), (model.z_alpha_bounds[0], model.m_alpha_bounds[0]),
                       (model.z_alpha_bounds[1], model.m_alpha_bounds[1]))
    system = AffineParameterDependentSystem(S0, terms, n, box, input_names=["r", "delta_m"],
                                            output_names=["z1", "z2", "e", "q"])
    return system, 2, 1


@dataclass(frozen=True)
class MissilePolyOptions:
    """Settings of ``designs/missile_poly``.

    Attributes
    ----------
    frequency_scale : float
        Time scaling ``s -> s / omega_s`` of the vertex plants before the LMIs
        (``A, B`` divided by ``omega_s``), undone on the controllers
        (``A_K, B_K`` multiplied back); norms are invariant.  1 = none.
    synthesis : dict
        Keyword options of :func:`~lmicontrol.synthesis.polytopic.polytopic_hinf`.
    frozen_points : int
        Seeded random frozen points of the box checked after the synthesis
        (besides the 4 corners).
    balance_weights : bool
    seed : int
    """

    frequency_scale: float = 1.0
    synthesis: dict = field(default_factory=dict)
    frozen_points: int = 200
    balance_weights: bool = True
    seed: int = 0

    def __post_init__(self):
        if not float(self.frequency_scale) > 0:
            raise ConfigError("MissilePolyOptions: frequency_scale must be > 0")
        if int(self.frozen_points) < 0:
            raise ConfigError("MissilePolyOptions: frozen_points must be >= 0")


@dataclass
class MissilePolyProblem:
    """Plant, vertex data, box and options of ``missile_poly``.

    Attributes
    ----------
    design_id : str
    model : MissileModel
    system : AffineParameterDependentSystem
    plant : PolytopicPlant
        The 4 corner plants (exact), ``plant.box`` the box of ``(Z_alpha, M_alpha)``.
    nmeas, ncon : int
    options : MissilePolyOptions
    simulation : dict
        ``designs/<plant>/simulation`` and the trajectories (``trajectory_1``, ``trajectory_2``).
    """

    design_id: str
    model: MissileModel
    system: AffineParameterDependentSystem
    plant: PolytopicPlant
    nmeas: int
    ncon: int
    options: MissilePolyOptions
    simulation: dict

    @property
    def box(self) -> ParameterBox:
        return self.plant.box


def missile_poly_problem(config: dict, design_id: str = "missile_poly") -> MissilePolyProblem:
    """``designs/<design_id>`` with the weights, trajectories and simulation settings of the design it names.

    The section's ``plant`` key names the LFT design whose interconnection is
    reused (``missile_gs``: weights (7.3.2)-(7.3.3), ``simulation``,
    ``trajectory_1``, ``trajectory_2``); its own keys are ``frequency_scale``,
    ``synthesis``, ``frozen_points``.  Box: ``missile/parameter_bounds``.

    Raises
    ------
    ConfigError
        Missing sections or invalid values.
    """
    try:
        section = config["designs"][design_id]
        base = config["designs"][section.get("plant", "missile_gs")]
    except KeyError as exc:
        raise ConfigError(f"config: missing designs section {exc}") from None
    bounds = config["missile"]["parameter_bounds"]
    model = MissileModel(bounds["Z_alpha"], bounds["M_alpha"])
    weights = {name: weight_from_spec(spec, name) for name, spec in base["weights"].items()}
    options = MissilePolyOptions(frequency_scale=float(section.get("frequency_scale", 1.0)),
                                 synthesis=dict(section.get("synthesis", {})),
                                 frozen_points=int(section.get("frozen_points", 200)),
                                 balance_weights=bool(section.get("balance_weights", True)),
                                 seed=int(config["numerics"]["random_seed"]))
    system, nmeas, ncon = missile_polytopic_plant(model, weights["W1"], weights["W2"], options.balance_weights)
    plant = polytopic_plant_from_affine(system, nmeas, ncon)
    sim = {"simulation": dict(base["simulation"]), "trajectory_1": base["trajectory_1"],
           "trajectory_2": base["trajectory_2"]}
    return MissilePolyProblem(design_id=design_id, model=model, system=system, plant=plant, nmeas=nmeas,
                              ncon=ncon, options=options, simulation=sim)


@dataclass
class MissilePolyDesign:
    """Result of :func:`missile_poly_design`: vertex controllers (original time scale) and checks."""

    problem: MissilePolyProblem
    result: PolytopicHinfResult
    vertex_controllers: list
    frozen: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    @property
    def gamma(self) -> float:
        return float(self.result.gamma)

    @property
    def order(self) -> int:
        return int(self.result.order)


def _time_scaled(P: control.StateSpace, omega: float) -> control.StateSpace:
    A, B, C, D = control.ssdata(P)
    return control.ss(A / omega, B / omega, C, D)


def missile_poly_design(problem: MissilePolyProblem) -> MissilePolyDesign:
    """Polytopic H-infinity synthesis (section 4.2) of the missile autopilot and its frozen-point check.

    The vertex plants are time-scaled by ``options.frequency_scale``, the kernel
    runs (certified bisection, vertex controllers, its own frozen checks on the
    scaled polytope), the controllers are scaled back
    (``K(s) = K'(s / omega_s)``: ``A_K = omega_s A_K'``, ``B_K = omega_s B_K'``),
    and :func:`missile_poly_frozen_check` verifies them on the original plant
    at the 4 corners and ``options.frozen_points`` seeded random points.

    Raises
    ------
    SynthesisError, VerificationError
        From the kernel.
    """
    w = float(problem.options.frequency_scale)
    t0 = time.perf_counter()
    scaled = PolytopicPlant([_time_scaled(P, w) for P in problem.plant.vertices], problem.nmeas, problem.ncon,
                            box=problem.box)
    opts = dict(problem.options.synthesis)
    opts.setdefault("seed", problem.options.seed)
    result = polytopic_hinf(scaled, **opts)
    Ks = []
    for K in result.vertex_controllers:
        A, B, C, D = control.ssdata(K)
        Ks.append(control.ss(A * w, B * w, C, D) if A.shape[0] else control.ss([], [], [], D))
    t1 = time.perf_counter()
    frozen = missile_poly_frozen_check(problem, Ks, result.gamma, problem.options.frozen_points,
                                       problem.options.seed)
    return MissilePolyDesign(problem=problem, result=result, vertex_controllers=Ks, frozen=frozen,
                             timings={"synthesis": t1 - t0, "frozen_check": time.perf_counter() - t1})


def missile_poly_frozen_check(problem: MissilePolyProblem, vertex_controllers, gamma: float, n_points: int,
                              seed: int = 0) -> dict:
    """Frozen loops ``F_l(P(p), K(p))`` on the original (unscaled) plant at the corners and random points.

    ``verify_controller`` (stability, linfnorm cross-checked) with the claimed
    ``gamma``; the points are ``np.random.default_rng(seed)`` uniform in the box.

    Returns
    -------
    dict
        ``n_points``, ``all_stable``, ``worst_norm`` (largest verified norm),
        ``worst_p``, ``n_above_gamma`` (norm > gamma (1 + 1e-6)),
        ``n_norm_disagreements`` (linfnorm and the second method differ by more
        than ``verify_controller``'s tolerance; the larger value is kept),
        ``messages`` (up to 5), ``gamma``, ``seed``.
    """
    box = problem.box
    rng = np.random.default_rng(seed)
    points = list(box_corners(box)) + [box.denormalize(th) for th in box.sample_normalized(int(n_points), rng)]
    worst, worst_p, stable, above, disagree, msgs = 0.0, None, True, 0, 0, []
    for p in points:
        alpha = polytopic_coordinates(p, box)
        K = _combination(vertex_controllers, alpha)
        ver = verify_controller(problem.system.state_space(p), K, problem.nmeas, problem.ncon, None,
                                raise_on_failure=False)
        stable = stable and bool(ver["stable"])
        if not ver["stable"]:
            msgs.append(f"p = {np.round(p, 4).tolist()}: {ver['message']}")
            continue
        if ver["message"]:
            disagree += 1
            msgs.append(f"p = {np.round(p, 4).tolist()}: {ver['message']}")
        norm = float(ver["verified_norm"])
        above += norm > gamma * (1 + 1e-6)
        if norm > worst:
            worst, worst_p = norm, np.asarray(p).tolist()
    return {"n_points": len(points), "all_stable": bool(stable), "worst_norm": worst, "worst_p": worst_p,
            "n_above_gamma": int(above), "n_norm_disagreements": int(disagree), "messages": msgs[:5],
            "gamma": float(gamma), "seed": int(seed)}


def _combination(systems, alpha):
    mats = [control.ssdata(K) for K in systems]
    A, B, C, D = (sum(a * m[k] for a, m in zip(alpha, mats)) for k in range(4))
    return control.ss(A, B, C, D) if A.shape[0] else control.ss([], [], [], D)


def missile_poly_controller_matrices(problem: MissilePolyProblem, vertex_controllers, *, clip: bool = True):
    """``matrices(p) -> (A_K, B_K, C_K, D_K)`` of ``K(p) = sum alpha_i(p) K_i`` at ``p = (Z_alpha, M_alpha)``.

    For :class:`lmicontrol.simulation.ScheduledController`; ``clip`` projects
    ``p`` onto the box first (``False``: :class:`ConfigError` outside).
    """
    A, B, C, D = (np.stack([np.asarray(M, float) for M in mats])
                  for mats in zip(*[control.ssdata(K) for K in vertex_controllers]))
    box = problem.box
    lo, hi = np.asarray(box.lower, float), np.asarray(box.upper, float)

    def matrices(p):
        p = np.asarray(p, float)
        alpha = polytopic_coordinates(np.clip(p, lo, hi) if clip else p, box)
        return (np.tensordot(alpha, A, axes=1), np.tensordot(alpha, B, axes=1), np.tensordot(alpha, C, axes=1),
                np.tensordot(alpha, D, axes=1))
    return matrices


def missile_poly_simulation(problem: MissilePolyProblem, vertex_controllers) -> dict:
    """Unit-step responses of ``a_zv`` along trajectories 1 and 2 (Figure 7.3 with the polytopic controller).

    The missile of section 7.2 with ``(Z_alpha(t), M_alpha(t))`` on each
    trajectory (:func:`lmicontrol.trajectories.missile_trajectories`), the
    controller ``u = K(p(t)) [e; q]`` scheduled with the same parameters,
    settings of ``designs/missile_gs/simulation``.

    Returns
    -------
    dict
        Per trajectory: ``result`` (SimulationResult) and ``metrics``
        (``settling_time_s`` in the configured band, ``settling_time_5pct_s``,
        ``overshoot_percent``, ``final_value``, ``peak_fin_deflection``,
        ``parameters_inside_box``, ``integrator``).
    """
    from ..simulation import ScheduledController, simulate_closed_loop
    from ..trajectories import missile_trajectories
    from ..analysis.responses import settling_time
    settings = problem.simulation["simulation"]
    step = float(settings["reference_step"])
    matrices = missile_poly_controller_matrices(problem, vertex_controllers)
    box, missile = problem.box, problem.model
    out = {}
    for name, trajectory in missile_trajectories(problem.simulation).items():
        def sched(t, x, y, trajectory=trajectory):
            return np.array(trajectory(t), float)
        controller = ScheduledController(matrices, sched, name="missile_poly K(p)")
        res = simulate_closed_loop(
            lambda t, x, v, trajectory=trajectory: missile.vector_field(x, v, trajectory(t)), controller,
            x0=np.zeros(2), t_final=settings["t_final"], output=lambda t, x: missile.C @ x,
            controller_input=lambda t, y: np.array([step - y[0], y[1]]), method=settings["method"],
            dt=settings["dt"], iteration=settings.get("iteration", "fixed-point"), record=sched,
            admissible=lambda t, x, y, trajectory=trajectory: box.contains(np.array(trajectory(t), float), tol=1e-9))
        a_zv = res.y[0]
        out[name] = {"result": res, "metrics": {
            "settling_time_s": settling_time(res.t, a_zv, step, band=settings["settling_band"]),
            "settling_time_5pct_s": settling_time(res.t, a_zv, step, band=0.05),
            "overshoot_percent": float(100 * max(0.0, (a_zv.max() - step) / step)),
            "final_value": float(a_zv[-1]),
            "peak_fin_deflection": float(np.max(np.abs(res.u))),
            "parameters_inside_box": bool(np.all(res.admissible)),
            "integrator": res.stats.method}}
    return out
