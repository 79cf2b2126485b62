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


def _manip_dk_iteration(P, blocks, nmeas, ncon, omega, d_order, max_iter, rtol, dscale_range, hinf_options):
    """D-K iteration (thesis 3.6.1) with the D-scale data clipped to ``dscale_range`` before the fit.

    The same steps as :func:`lmicontrol.synthesis.dk_iteration.dk_iteration` (K-step
    ``hinfsyn_lmi``, mu analysis of ``F_l(P, K)``, mu-weighted log-magnitude fit of every
    ``|d_i(j w)|``, ``scale_plant``), written out here only because that function has no
    option to bound the data: on this plant the optimal ``|d_i|`` of the delta blocks span
    eight decades (``1e-4`` ... ``1e4``: the delta channels carry the acceleration, which
    vanishes at low frequency), and scaled plants built from such fits made every K-step of
    ``hinfsyn_lmi`` fail numerically (benchmarks/mu_design_results.md).  Any positive
    ``D`` is admissible, so clipping never invalidates a mu bound -- it only makes the
    next K-step more conservative where the clip is active.  A K-step failure or a
    controller that does not stabilize the unscaled plant stops the iteration; the best
    iterate (smallest peak mu upper bound) is returned.
    """
    import time
    from .analysis.mu import mu_frequency_response
    from .analysis.verify import closed_loop, verify_controller
    from .errors import SynthesisError
    from .synthesis.dk_iteration import DKIterationRecord, DKIterationResult, fit_dscale, scale_plant
    from .synthesis.hinf_lmi import hinfsyn_lmi
    lo, hi = (None, None) if dscale_range is None else (float(dscale_range[0]), float(dscale_range[1]))
    history, dfits, Pk, best = [], [None] * len(blocks), P, None
    termination = f"max_iter = {max_iter} reached"
    for it in range(1, int(max_iter) + 1):
        t0 = time.perf_counter()
        try:
            res = hinfsyn_lmi(Pk, nmeas, ncon, **(hinf_options or {}))
        except SynthesisError as exc:
            if it == 1:
                raise
            termination = f"K-step of iteration {it} failed after {time.perf_counter() - t0:.0f} s: " \
                          f"{type(exc).__name__}: {exc}"
            break
        K = res.controller
        ver = verify_controller(P, K, nmeas, ncon, None, raise_on_failure=False)
        if not ver["stable"]:
            termination = (f"controller of iteration {it} does not stabilize the unscaled plant "
                           f"(spectral abscissa {ver['spectral_abscissa']:.3g})")
            break
        N = closed_loop(P, K, nmeas, ncon)
        mu = mu_frequency_response(N, omega, blocks)                          # step 3
        steps = res.info.get("solver_steps", [])
        rec = DKIterationRecord(
            iteration=it, gamma=float(res.gamma), mu_peak_upper=mu.peak_upper, mu_peak_lower=mu.peak_lower,
            mu_peak_frequency=mu.peak_frequency, controller=K, controller_order=int(res.order),
            plant_order=int(Pk.nstates), d_orders=[0 if f is None else f.order for f in dfits],
            d_fits=list(dfits), mu=mu, time=0.0,
            hinf_info=dict(gamma_lmi=float(res.gamma_lmi), verified_norm=float(res.verified_norm),
                           time_total=res.info.get("time_total"), n_solver_steps=len(steps),
                           n_solver_failed=sum(1 for st in steps if st.get("status") == "solver failed")))
        history.append(rec)
        improved = best is None or rec.mu_peak_upper < best[0].mu_peak_upper * (1 - rtol)
        if best is None or rec.mu_peak_upper < best[0].mu_peak_upper:
            best = (rec, Pk)
        if not improved or it == max_iter:
            if not improved:
                termination = (f"peak mu upper bound did not improve by rtol = {rtol:g} at iteration {it} "
                               f"({rec.mu_peak_upper:.4g} vs best {best[0].mu_peak_upper:.4g})")
            rec.time = time.perf_counter() - t0
            break
        dmag = mu.dscale_magnitudes()                                        # steps 4-5
        if lo is not None:
            dmag = np.clip(dmag, lo, hi)
        weight = np.where(mu.upper > 0, mu.upper, 0.0)
        dfits = [fit_dscale(omega, dmag[:, i], d_order, weight=weight) for i in range(len(blocks) - 1)] + [None]
        Pk = scale_plant(P, blocks, dfits, nmeas, ncon)
        rec.time = time.perf_counter() - t0
    brec, bplant = best
    return DKIterationResult(controller=brec.controller, best_iteration=brec.iteration, mu_peak=brec.mu_peak_upper,
                             history=history, mu=brec.mu, closed_loop=closed_loop(P, brec.controller, nmeas, ncon),
                             scaled_plant=bplant, omega=omega, termination=termination,
                             info=dict(dk_blocks=blocks, d_orders=[d_order] * (len(blocks) - 1),
                                       dscale_range=dscale_range))


def manip_mu_design(config: dict, *, omega=None, d_order: int = 2, max_iter: int = 4, rtol: float = 0.01,
                    hinf_options: dict | None = None, true_structure: bool = True,
                    uncertainty_weight: str = "before_delta", dscale_range=(1e-2, 1e2)):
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
        Project configuration (``manipulator.parameters``, ``designs.manip_mu.weights``).
    omega : array_like, optional
        Frequency grid of the mu analysis and of the D fit (default
        :data:`MANIP_MU_OMEGA`).
    d_order : int
        Order of every fitted D-scale (default 2: the thesis's 36-state controller).
        Cost of one K-step of ``hinfsyn_lmi`` on this plant (2-core machine): about
        10 s on the 12-state unscaled plant, 100-180 s on the 24-state plant of
        ``d_order = 1``, and about 30 s *per Clarabel solve* (20-40 solves per
        K-step) on the 36-state plant of ``d_order = 2`` (benchmarks/mu_design_results.md).
    max_iter, rtol : int, float
        Passed to :func:`~lmicontrol.synthesis.dk_iteration.dk_iteration`.
    hinf_options : dict, optional
        Keyword arguments of ``hinfsyn_lmi`` for every K-step.
    true_structure : bool
        Also compute the mu curves of the final controller for the *true*
        structure (``delta1 I2``, ``delta2 I2`` repeated scalars -- real, treated
        as complex by :mod:`lmicontrol.analysis.mu`).
    uncertainty_weight : {"after_delta", "before_delta"}
        Position of ``Wu`` relative to ``Delta`` in the plant (same mu, different
        unscaled first K-step; see :func:`~lmicontrol.interconnect.manipulator_mu_plant`).
        Default "before_delta": with ``Wu`` after ``Delta`` the unscaled plant has a
        feedthrough of norm 227 that no controller changes, and the first (D = I) K-step
        is designed against it (mu_RP 8.5 instead of 3.4).
    dscale_range : (float, float) or None
        The mu D-scale data are clipped to this range (relative to the performance
        block, d = 1) before the fit (see :func:`_manip_dk_iteration`); None: no clip,
        i.e. exactly :func:`~lmicontrol.synthesis.dk_iteration.dk_iteration`.

    Returns
    -------
    dict
        ``controller`` (``u = K e``), ``dk`` (:class:`DKIterationResult`, its
        ``history`` is the D-K history), ``closed_loop``, ``plant``, ``info``
        (plant channel sizes and structures), ``omega``, ``rs_thesis``,
        ``rp_thesis`` (mu bounds for the thesis structure), ``rs_true``,
        ``rp_true`` (true repeated structure; None unless ``true_structure``),
        ``timings`` (seconds).
    """
    import time
    from .analysis.mu import robust_stability_performance
    from .synthesis.dk_iteration import dk_iteration
    t0 = time.perf_counter()
    _, _, plant, info = manip_mu_problem(config, uncertainty_weight)
    omega = MANIP_MU_OMEGA if omega is None else np.asarray(omega, float)
    if dscale_range is None:
        dk = dk_iteration(plant, info["rp_thesis"], info["nmeas"], info["ncon"], omega=omega, d_order=d_order,
                          max_iter=max_iter, rtol=rtol, hinf_options=hinf_options, final_analysis=False)
    else:
        dk = _manip_dk_iteration(plant, info["rp_thesis"], info["nmeas"], info["ncon"], omega, d_order, max_iter,
                                 rtol, dscale_range, hinf_options)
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
