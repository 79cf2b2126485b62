"""Assembly of the case-study problems from configuration (shared by workflow scripts and tests)."""
from __future__ import annotations

import numpy as np

from .models import ManipulatorParameters, TwoLinkManipulator, RTAC, RTACParameters
from .weights import weight_from_spec
from .interconnect import mixed_sensitivity_plant, weighted_disturbance_plant


def design_weights(config: dict, design: str) -> dict:
    """The weights of ``designs/<design>`` as :class:`~lmicontrol.weights.Weight` objects."""
    return {name: weight_from_spec(spec, name) for name, spec in config["designs"][design]["weights"].items()}


def manipulator(config: dict) -> TwoLinkManipulator:
    return TwoLinkManipulator(ManipulatorParameters.from_config(config["manipulator"]["parameters"]))


def rtac(config: dict) -> RTAC:
    return RTAC(RTACParameters.from_config(config["rtac"]["parameters"]))


def manip_hinf_problem(config: dict):
    """Linearized manipulator at the design q2 and the mixed-sensitivity plant of section 5.4.1."""
    design = config["designs"]["manip_hinf"]
    linear = manipulator(config).linearize(0.0, np.deg2rad(design["q2_deg"]))
    w = design_weights(config, "manip_hinf")
    plant, sizes = mixed_sensitivity_plant(linear, w["W1"], w["W2"], w["W3"])
    return linear, plant, sizes


def rtac_hinf_problem(config: dict, theta_deg: float):
    """RTAC linearized at ``theta_deg`` and the augmented plant of section 6.3 (w = F, u = N, y = [theta z])."""
    linear = rtac(config).linearize(np.deg2rad(theta_deg))
    w = design_weights(config, "rtac_hinf")
    plant, sizes = weighted_disturbance_plant(linear, 1, w["W2"], w["W3"])
    return linear, plant, sizes


def lft_controller_box(meta: dict):
    """The parameter box stored with a cached LFT plant or controller (``lft_synthesis`` metadata)."""
    from .lft import ParameterBox
    return ParameterBox(tuple(meta["parameter_names"]), tuple(meta["parameter_lower"]),
                        tuple(meta["parameter_upper"]))


def scheduled_lft_controller(controller, meta: dict, scheduling):
    """Simulator controller ``u = F_l(K, Theta(p)) y`` (4.3.6) for a cached LFT controller.

    ``scheduling(t, x, y)`` returns the *physical* parameters ``p``; they are
    normalized with the box stored in ``meta``.
    """
    from .lft import theta_matrix, scheduled_controller_matrices
    from .simulation import ScheduledController
    box, blocks = lft_controller_box(meta), meta["block_sizes"]
    r = int(sum(blocks))
    return ScheduledController(
        lambda p: scheduled_controller_matrices(controller, theta_matrix(box.normalize(p), blocks), r),
        scheduling=scheduling)


def frozen_lft_controller(controller, meta: dict, p):
    """LTI controller ``F_l(K, Theta(p))`` frozen at the physical parameters ``p``."""
    from .lft import theta_matrix, lower_lft
    blocks = meta["block_sizes"]
    return lower_lft(controller, theta_matrix(lft_controller_box(meta).normalize(p), blocks), int(sum(blocks)))


# ----------------------------------------------------------------------------- section 5.4.2
#: Frequency grid of the manipulator D-K iteration (rad/s): 61 log-spaced points, 10 per
#: decade from 1e-3 to 1e3 -- it covers the weight corners (W1: 0.003, 0.6; Wu: 2, 200) and
#: the thesis's mu peaks (0.17 and 4.94 rad/s).  Not stated in the thesis (docs/assumptions.md 30).
MANIP_MU_OMEGA = np.logspace(-3.0, 3.0, 61)


def manip_mu_problem(config: dict, uncertainty_weight: str = "after_delta"):
    """Manipulator model, (5.4.5) weights and the generalized plant of Figure 5.12 (section 5.4.2).

    ``uncertainty_weight`` is passed to :func:`~lmicontrol.interconnect.manipulator_mu_plant`.
    """
    from .interconnect import manipulator_mu_plant
    man = manipulator(config)
    weights = design_weights(config, "manip_mu")
    plant, info = manipulator_mu_plant(man.params, weights, uncertainty_weight=uncertainty_weight)
    return man, weights, plant, info


def fixed_q2_closed_loop(closed_loop_sys, q2: float):
    """``F_U(N, diag(cos q2 I2, sin q2 I2))``: the delta-channels of the closed loop closed at ``q2``.

    ``closed_loop_sys`` is ``F_l(P, K)`` of :func:`~lmicontrol.interconnect.manipulator_mu_plant`
    (inputs ``[w_delta1, w_delta2, w_Delta, r]``, outputs ``[z_delta1, z_delta2, z_Delta, W1 e, W2 u]``);
    the result has inputs ``[w_Delta, r]`` and outputs ``[z_Delta, W1 e, W2 u]`` -- the
    "actual" analysis of Figures 5.17-5.18, where only the 2x2 complex Delta remains.
    """
    from .lft import upper_lft
    Theta = np.zeros((4, 4))
    Theta[0:2, 0:2] = np.cos(q2) * np.eye(2)
    Theta[2:4, 2:4] = np.sin(q2) * np.eye(2)
    return upper_lft(closed_loop_sys, Theta, 4)


def manip_mu_fixed_q2_analysis(closed_loop_sys, q2_values, omega, *, worst_case: bool = False,
                               alpha: float = 1.0):
    """Per-q2 robust stability / performance with only the 2x2 complex Delta (Figures 5.17-5.18).

    For each ``q2`` (radians) the delta-channels are closed at ``(cos q2, sin q2)``
    (:func:`fixed_q2_closed_loop`); robust stability is ``mu`` of the Delta channel
    (a single full block, so ``mu = sigma_max``) and robust performance is ``mu``
    of ``[Delta, performance]``.  With ``worst_case`` the worst-case gain
    ``max_{||Delta||_inf <= alpha} ||F_U(N_q2, Delta)||_inf`` (upper bound) is also computed.

    Returns
    -------
    list of dict
        Per ``q2``: ``q2``, ``stable`` (nominal closed loop at ``q2``), ``rs_peak``,
        ``rs_frequency``, ``rp_peak``, ``rp_frequency`` and (``worst_case``) ``wc_upper``,
        ``wc_lower``, ``wc_frequency``.
    """
    from .analysis.mu import BlockStructure, robust_stability_performance, worst_case_gain
    unc = BlockStructure.full(2, 2)
    out = []
    for q2 in np.atleast_1d(np.asarray(q2_values, float)):
        Nq = fixed_q2_closed_loop(closed_loop_sys, q2)
        stable = bool(np.max(np.linalg.eigvals(np.asarray(Nq.A)).real) < 0) if Nq.nstates else True
        row = {"q2": float(q2), "stable": stable}
        rs, rp = robust_stability_performance(Nq, omega, unc, 2, 4)
        row.update(rs_peak=rs.peak_upper, rs_frequency=rs.peak_frequency,
                   rp_peak=rp.peak_upper, rp_frequency=rp.peak_frequency, rs=rs, rp=rp)
        if worst_case and stable:
            wc = worst_case_gain(Nq, unc, alpha, omega)
            row.update(wc=wc)
        out.append(row)
    return out


def manip_mu_omega(config: dict) -> np.ndarray:
    """Frequency grid of the manipulator D-K iteration: ``designs/manip_mu/dk/omega`` (log-spaced,
    ``decades`` = exponents of the ends), else :data:`MANIP_MU_OMEGA`."""
    spec = config["designs"]["manip_mu"].get("dk", {}).get("omega")
    if spec is None:
        return MANIP_MU_OMEGA
    lo, hi = spec["decades"]
    return np.logspace(float(lo), float(hi), int(spec["points"]))


def manip_mu_design(config: dict, *, options=None, omega=None, true_structure: bool = True,
                    uncertainty_weight: str = "before_delta"):
    """mu-synthesis of section 5.4.2 by D-K iteration (thesis 3.6.1) on the plant of Figure 5.12.

    Uncertainty treatment for the synthesis as in the thesis (mu-Toolbox
    ``dkitgui``): ``delta1``, ``delta2`` as *non-repeated* complex 2x2 full
    blocks, the unmodelled dynamics ``Delta`` a full 2x2 block, and a full
    2x4 performance block (``r -> [W1 e, W2 u]``).  Controller order =
    12 (plant and weights) + ``d_order`` x 4 (channels per block) x 3
    (fitted blocks): ``d_order = 2`` gives the thesis's 36 (section 5.4.2).

    Parameters
    ----------
    config : dict
        Project configuration (``manipulator.parameters``, ``designs.manip_mu.weights``,
        ``designs.manip_mu.dk``).
    options : DKOptions, optional
        D-K options (default ``DKOptions.from_config(designs/manip_mu/dk)``).
    omega : array_like, optional
        Frequency grid of the mu analysis and of the D fit (default :func:`manip_mu_omega`).
    true_structure : bool
        Also compute the mu curves of the final controller for the *true*
        structure (``delta1 I2``, ``delta2 I2`` repeated scalars -- real, treated
        as complex by :mod:`lmicontrol.analysis.mu`).
    uncertainty_weight : {"after_delta", "before_delta"}
        Position of ``Wu`` relative to ``Delta`` in the plant (same mu, different
        unscaled first K-step; see :func:`~lmicontrol.interconnect.manipulator_mu_plant`).
        Default "before_delta" (docs/assumptions.md 39).

    Returns
    -------
    dict
        ``controller`` (``u = K e``), ``dk`` (:class:`DKIterationResult`, ``dk.log()``
        is the per-iteration history), ``closed_loop``, ``plant``, ``info``
        (plant channel sizes and structures), ``omega``, ``rs_thesis``,
        ``rp_thesis`` (mu bounds for the thesis structure), ``rs_true``,
        ``rp_true`` (true repeated structure; None unless ``true_structure``),
        ``timings`` (seconds).
    """
    import time
    from .analysis.mu import robust_stability_performance
    from .synthesis.dk_iteration import DKOptions, dk_iteration
    t0 = time.perf_counter()
    _, _, plant, info = manip_mu_problem(config, uncertainty_weight)
    omega = manip_mu_omega(config) if omega is None else np.asarray(omega, float)
    if options is None:
        options = DKOptions.from_config(config["designs"]["manip_mu"].get("dk", {}))
    dk = dk_iteration(plant, info["rp_thesis"], info["nmeas"], info["ncon"], options, omega=omega)
    t_dk = time.perf_counter() - t0
    N = dk.closed_loop
    t1 = time.perf_counter()
    rs_thesis, rp_thesis = robust_stability_performance(N, omega, info["uncertainty_thesis"], 2, 4)
    t_thesis = time.perf_counter() - t1
    rs_true = rp_true = None
    t_true = 0.0
    if true_structure:
        t1 = time.perf_counter()
        rs_true, rp_true = robust_stability_performance(N, omega, info["uncertainty_true"], 2, 4)
        t_true = time.perf_counter() - t1
    return {"controller": dk.controller, "dk": dk, "closed_loop": N, "plant": plant, "info": info,
            "omega": omega, "rs_thesis": rs_thesis, "rp_thesis": rp_thesis, "rs_true": rs_true,
            "rp_true": rp_true,
            "timings": {"dk_iteration": t_dk, "mu_thesis_structure": t_thesis, "mu_true_structure": t_true,
                        "total": time.perf_counter() - t0}}


def manip_lpv_problem(config: dict):
    """Descriptor LPV generalized plant of section 5.4.3 from the config: ``(system, nmeas, ncon)``.

    Pre-filtered quasi-LPV manipulator (5.4.17)-(5.4.20) with ``T`` of
    ``manipulator/lpv``, the weights of ``designs/manip_lpv`` and the box of
    Table 5.2 (:func:`lmicontrol.synthesis.polytopic.manipulator_polytopic_problem`).
    """
    from .synthesis.polytopic import manipulator_polytopic_problem
    lpv = config["manipulator"]["lpv"]
    weights = design_weights(config, "manip_lpv")
    bounds = [tuple(lpv["parameter_bounds"][name]) for name in ("p1", "p2", "p3")]
    return manipulator_polytopic_problem(manipulator(config), lpv["prefilter_time_constant"], bounds,
                                         W1=weights["W1"], W2=weights["W2"])
