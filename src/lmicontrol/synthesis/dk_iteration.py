"""mu-synthesis by D-K iteration (thesis section 3.6.1, steps 1-7).

The iteration alternates (thesis 3.6.1)

    min_K ( min_{D in D} || D F_l(P, K) D^-1 ||_inf )

between a **K-step** (H-infinity synthesis, :func:`~lmicontrol.synthesis.hinf_lmi.hinfsyn_lmi`,
on the D-scaled plant ``D_L(s) P D_R(s)^-1``) and a **D-step** (mu analysis of the
closed loop ``N = F_l(P, K)`` on a frequency grid, then a fit of every
frequency-dependent D-scale magnitude ``|d_i(j w)|`` by a stable,
minimum-phase real-rational ``d_i(s)``).  Steps of the thesis:

1. model the plant ``P`` (inputs ``[w, u]``, outputs ``[z, y]``; ``w``/``z`` ordered
   as the blocks of the structure, the last block usually the performance block);
2. K-step on the unscaled plant (iteration 1 = the plain H-infinity design);
3. mu analysis of ``F_l(P, K)``, D-scales saved per frequency;
4. fit ``d_i(s)`` of order ``d_order`` to ``|d_i(j w)|``
   (:func:`fit_dscale`);
5. absorb ``D_L(s) = diag(d_i(s) I_{n_z,i})`` and ``D_R(s)^-1 = diag(d_i(s)^-1 I_{n_w,i})``
   into the plant (:func:`scale_plant`): the plant, and hence the full-order
   controller, grows by ``sum_i order_i (n_z,i + n_w,i)`` states -- "twice the
   number of states in D(s)" of the thesis for square blocks;
6. K-step on the scaled plant;
7. back to 3 until the peak mu upper bound fails to improve by the relative
   amount ``rtol`` (or ``max_iter``); the best iterate is returned.

Blocks.  The D-step uses scalar scalings ``d_i(s) I``: a structure with repeated
scalar blocks ``delta I_r`` is replaced for the iteration by ``r`` independent
1x1 blocks (the "uncorrelated" approximation of thesis 3.6.1, a subset of the
exact full Hermitian D-set, so every bound stays valid), and real blocks are
treated as complex (as the thesis did).  The final analysis of the best
controller is repeated with the *true* structure (full ``D_i``).

Guarantees checked on every iterate: every controller comes from
``hinfsyn_lmi`` (its own verification on the scaled plant); the closed loop on
the *unscaled* plant is verified internally stable
(:func:`~lmicontrol.analysis.verify.verify_controller`); and, because
``F_l(D_L P D_R^-1, K) = D_L F_l(P, K) D_R^-1`` and the fitted ``D(j w)`` is an
admissible constant scaling at every frequency, the mu upper bound of the
closed loop is below the K-step level ``gamma`` at every frequency (fitting
errors only make ``gamma`` larger than the previous mu peak, never invalidate
the bound).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import scipy.optimize as sopt
import control

from ..errors import ConfigError, SynthesisError, VerificationError
from ..analysis.mu import BlockStructure, MuFrequencyResponse, mu_frequency_response
from ..analysis.verify import closed_loop, partition_plant, verify_controller
from .hinf_lmi import hinfsyn_lmi

__all__ = ["fit_dscale", "DScaleFit", "scale_plant", "dk_iteration", "DKIterationRecord",
           "DKIterationResult", "default_frequency_grid"]


# ===================================================================================== D fitting
@dataclass
class DScaleFit:
    """A fitted D-scale ``d(s)`` (stable, minimum phase, biproper, positive DC sign).

    Attributes
    ----------
    tf : control.TransferFunction
        ``d(s)``; poles and zeros in the open left half plane.
    order : int
    rms_log10_error : float
        Weighted RMS of ``log10 |d(j w)| - log10 |d_data|`` on the grid.
    max_log10_error : float
    """

    tf: control.TransferFunction
    order: int
    rms_log10_error: float
    max_log10_error: float

    @property
    def inverse(self) -> control.TransferFunction:
        """``1 / d(s)`` (stable, since ``d`` is minimum phase)."""
        num, den = self.tf.num[0][0], self.tf.den[0][0]
        return control.tf(den, num)

    def magnitude(self, omega) -> np.ndarray:
        return np.abs(np.asarray(self.tf(1j * np.asarray(omega, float))).ravel())


def _sections(order):
    """(number of quadratic sections, has first-order section)."""
    return order // 2, order % 2


def _poly_from_params(p, order):
    """Monic Hurwitz polynomial from log-coefficients: quadratics s^2 + e^a s + e^b, then s + e^c.

    Every real monic Hurwitz polynomial factors into such sections (positive
    coefficients of a quadratic <=> both roots in the open left half plane), so
    this parametrization covers all stable / minimum-phase factors.
    """
    nq, nl = _sections(order)
    poly = np.array([1.0])
    for q in range(nq):
        poly = np.polymul(poly, [1.0, np.exp(p[2 * q]), np.exp(p[2 * q + 1])])
    if nl:
        poly = np.polymul(poly, [1.0, np.exp(p[2 * nq])])
    return poly


def _log_mag_sections(p, order, s):
    nq, nl = _sections(order)
    out = np.zeros(s.shape)
    for q in range(nq):
        out += np.log(np.abs(s * s + np.exp(p[2 * q]) * s + np.exp(p[2 * q + 1])))
    if nl:
        out += np.log(np.abs(s + np.exp(p[2 * nq])))
    return out


def _init_section_params(freqs, order, zeta=0.7):
    nq, nl = _sections(order)
    p = []
    for q in range(nq):
        wn = freqs[q]
        p += [np.log(2 * zeta * wn), np.log(wn * wn)]
    if nl:
        p.append(np.log(freqs[-1]))
    return p


def fit_dscale(omega, magnitude, order: int, *, weight=None, n_starts: int = 24, seed: int = 0,
               root_decades: float = 0.0) -> DScaleFit:
    """Fit a stable, minimum-phase real-rational ``d(s)`` of given order to ``|d(j w)|`` data.

    Method: nonlinear least squares (``scipy.optimize.least_squares``) on the
    log-magnitude,

        min  sum_k weight_k ( log|d(j w_k)| - log magnitude_k )^2,

    with ``d(s) = g prod(num sections) / prod(den sections)``, each section
    ``s^2 + e^a s + e^b`` or ``s + e^c`` (Hurwitz for every real parameter
    value, so stability and minimum phase are built in, and biproper so that
    ``1/d`` is proper and stable).  The fit is started from ``n_starts``
    seeded random section frequencies in the data range plus the flat fit,
    and the best local solution is kept.  ``order = 0`` gives the weighted
    geometric mean.  (The mu-Toolbox's ``fitmag`` does a linear fit of
    ``|d|^2`` followed by spectral factorization; this direct log-magnitude
    fit is simpler and stays minimum phase by construction.)

    Parameters
    ----------
    omega : array_like
        Frequencies (rad/s, > 0).
    magnitude : array_like
        ``|d(j w)| > 0`` at ``omega``.
    order : int
        Number of poles (= number of zeros) of ``d(s)``.
    weight : array_like, optional
        Nonnegative weights (e.g. the mu upper bound: the fit matters most
        where mu is large).  Default uniform.
    n_starts, seed : int
        Random starts and their seed.
    root_decades : float
        Poles and zeros (section natural frequencies) are kept within
        ``root_decades`` decades of the data range (default 0: inside the grid).
        Data that keep falling or rising at the grid ends (where the optimal
        D-scale is not unique) otherwise push a root far out, which adds a very
        fast, badly conditioned mode to the scaled plant; on the test problem a
        zero at 1.7e3 rad/s (grid up to 1e3) made the LMI solver fail at feasible
        levels of the next K-step.

    Returns
    -------
    DScaleFit
    """
    omega = np.asarray(omega, float).ravel()
    mag = np.asarray(magnitude, float).ravel()
    if omega.shape != mag.shape or omega.size == 0:
        raise ConfigError("fit_dscale: omega and magnitude must be non-empty arrays of the same length")
    if np.any(omega <= 0) or np.any(~np.isfinite(mag)) or np.any(mag <= 0):
        raise ConfigError("fit_dscale: needs omega > 0 and finite magnitudes > 0")
    if int(order) != order or order < 0:
        raise ConfigError(f"fit_dscale: order must be a nonnegative integer, got {order}")
    order = int(order)
    w = np.ones_like(omega) if weight is None else np.asarray(weight, float).ravel()
    if w.shape != omega.shape or np.any(w < 0) or not np.any(w > 0):
        raise ConfigError("fit_dscale: weight must be nonnegative, not all zero, one per frequency")
    sw = np.sqrt(w / w.max())
    y = np.log(mag)
    s = 1j * omega
    npar = order                                   # per polynomial: 2 per quadratic, 1 per linear
    if order == 0:
        g = float(np.exp(np.sum(sw ** 2 * y) / np.sum(sw ** 2)))
        tf = control.tf([g], [1.0])
        e = (np.log(g) - y) / np.log(10)
        return DScaleFit(tf, 0, float(np.sqrt(np.sum(sw ** 2 * e ** 2) / np.sum(sw ** 2))),
                         float(np.max(np.abs(e))), )

    def resid(p):
        lg, pn, pd = p[0], p[1:1 + npar], p[1 + npar:]
        return sw * (lg + _log_mag_sections(pn, order, s) - _log_mag_sections(pd, order, s) - y)

    lo_w, hi_w = omega.min(), omega.max()
    # bounds keep the section frequencies near the data (no runaway roots)
    lb_f, ub_f = np.log(lo_w * 10.0 ** -root_decades), np.log(hi_w * 10.0 ** root_decades)
    nq, nl = _sections(order)
    lbs, ubs = [], []
    for _ in range(nq):
        # s^2 + 2 zeta wn s + wn^2 with wn in range and 1e-3 <= zeta <= 2 (approximately, via bounds)
        lbs += [np.log(2e-3) + lb_f, 2 * lb_f]; ubs += [np.log(4.0) + ub_f, 2 * ub_f]
    if nl:
        lbs.append(lb_f); ubs.append(ub_f)
    lb = np.array([-np.inf] + lbs + lbs); ub = np.array([np.inf] + ubs + ubs)
    rng = np.random.default_rng(seed)
    starts = []
    flat = np.geomspace(lo_w, hi_w, nq + nl) if nq + nl > 1 else np.array([np.sqrt(lo_w * hi_w)])
    pn0 = _init_section_params(flat, order)
    starts.append(np.array([np.mean(y)] + pn0 + pn0))
    for _ in range(n_starts):
        fz = np.exp(rng.uniform(np.log(lo_w), np.log(hi_w), nq + nl))
        fp = np.exp(rng.uniform(np.log(lo_w), np.log(hi_w), nq + nl))
        pz, pp = _init_section_params(np.sort(fz), order), _init_section_params(np.sort(fp), order)
        p0 = np.array([0.0] + pz + pp)
        p0[0] = np.mean(y - (_log_mag_sections(pz, order, s) - _log_mag_sections(pp, order, s)))
        starts.append(np.clip(p0, lb + 1e-9, ub - 1e-9))
    best = None
    for p0 in starts:
        p0 = np.clip(p0, np.where(np.isfinite(lb), lb + 1e-9, -1e9), np.where(np.isfinite(ub), ub - 1e-9, 1e9))
        r = sopt.least_squares(resid, p0, bounds=(lb, ub), method="trf", xtol=1e-12, ftol=1e-12,
                               gtol=1e-12, max_nfev=2000)
        if best is None or r.cost < best.cost:
            best = r
    p = best.x
    num = np.exp(p[0]) * _poly_from_params(p[1:1 + npar], order)
    den = _poly_from_params(p[1 + npar:], order)
    tf = control.tf(num, den)
    e = (resid(p) / np.where(sw > 0, sw, 1.0)) / np.log(10)
    rms = float(np.sqrt(np.sum(sw ** 2 * e ** 2) / np.sum(sw ** 2)))
    return DScaleFit(tf, order, rms, float(np.max(np.abs(e))))


# ===================================================================================== scaled plant
def _dk_structure(blocks: BlockStructure) -> BlockStructure:
    """All-full structure used by the D-step (repeated scalars -> independent 1x1 blocks)."""
    return blocks if blocks.all_full else blocks.independent_scalars()


def scale_plant(P, blocks: BlockStructure, dfits: Sequence, nmeas: int, ncon: int) -> control.StateSpace:
    """D-scaled plant ``diag(D_L(s), I_y) P diag(D_R(s)^-1, I_u)`` (thesis 3.6.1, step 5).

    Parameters
    ----------
    P : control.StateSpace
        Plant, inputs ``[w, u]``, outputs ``[z, y]`` with ``w``/``z`` ordered as ``blocks``.
    blocks : BlockStructure
        All-full structure (one scalar ``d_i(s)`` per block).
    dfits : sequence
        One entry per block: a :class:`DScaleFit`, a ``control.TransferFunction``
        (stable, minimum phase, biproper), a positive float, or None (= 1).
    nmeas, ncon : int

    Returns
    -------
    control.StateSpace
        Same input/output layout; ``n_P + sum_i order_i (n_z,i + n_w,i)`` states.
        Its closed loop with any ``K`` is ``D_L F_l(P, K) D_R^-1``.
    """
    if not blocks.all_full:
        raise ConfigError("scale_plant: needs an all-full structure (use BlockStructure.independent_scalars)")
    if len(dfits) != len(blocks):
        raise ConfigError(f"scale_plant: {len(dfits)} D-scales for {len(blocks)} blocks")
    P = control.ss(P)
    if P.ninputs != blocks.n_w + ncon or P.noutputs != blocks.n_z + nmeas:
        raise ConfigError(f"scale_plant: P has {P.ninputs} inputs / {P.noutputs} outputs; the structure "
                          f"{blocks!r} with ncon={ncon}, nmeas={nmeas} needs {blocks.n_w + ncon} / "
                          f"{blocks.n_z + nmeas}")
    left, right = [], []
    for b, d in zip(blocks.blocks, dfits):
        if d is None:
            tf = control.tf([1.0], [1.0])
        elif isinstance(d, DScaleFit):
            tf = d.tf
        elif isinstance(d, control.TransferFunction):
            tf = d
        else:
            if not float(d) > 0:
                raise ConfigError(f"scale_plant: a constant D-scale must be positive, got {d}")
            tf = control.tf([float(d)], [1.0])
        num, den = np.atleast_1d(tf.num[0][0]), np.atleast_1d(tf.den[0][0])
        d_ss = control.ss(control.tf(num, den))
        dinv_ss = control.ss(control.tf(den, num))
        left += [d_ss] * b.n_z
        right += [dinv_ss] * b.n_w
    eye_y = control.ss([], [], [], np.eye(nmeas))
    eye_u = control.ss([], [], [], np.eye(ncon))
    DL = control.append(*left, eye_y)
    DRinv = control.append(*right, eye_u)
    # u = u, w = D_R^-1 w~  ;  z~ = D_L z
    return control.series(DRinv, P, DL)


# ===================================================================================== iteration
def default_frequency_grid(P, n: int = 60) -> np.ndarray:
    """Log grid one decade beyond the plant's nonzero pole magnitudes, clipped to [1e-4, 1e5] rad/s."""
    mags = np.abs(np.linalg.eigvals(np.asarray(control.ss(P).A, float))) if control.ss(P).nstates else []
    mags = np.asarray([m for m in mags if m > 1e-9])
    lo = max(mags.min() / 10, 1e-4) if mags.size else 1e-2
    hi = min(mags.max() * 10, 1e5) if mags.size else 1e2
    if hi <= lo:
        hi = lo * 100
    return np.logspace(np.log10(lo), np.log10(hi), n)


@dataclass
class DKIterationRecord:
    """One D-K iteration.

    Attributes
    ----------
    iteration : int
        1-based; iteration 1 is the plain H-infinity design (``D = I``).
    gamma : float
        Level certified by ``hinfsyn_lmi`` for ``||D_L F_l(P, K) D_R^-1||_inf``
        (scaled plant of this iteration).
    mu_peak_upper, mu_peak_lower, mu_peak_frequency : float
        Peak over the grid of the mu bounds of ``F_l(P, K)`` (D-K structure) and the
        frequency of the upper peak.
    controller : control.StateSpace
    controller_order, plant_order : int
        Controller order and number of states of the scaled plant.
    d_orders : list of int
        Orders of the D-scales used in this K-step (all 0 in iteration 1).
    d_fits : list
        The :class:`DScaleFit` per block used in this K-step (None for the
        normalized last block and in iteration 1).
    mu : MuFrequencyResponse
        mu analysis of ``F_l(P, K)`` (D-K structure); its D-scales feed the next D-step.
    time : float
        Wall time of the iteration (s).
    """

    iteration: int
    gamma: float
    mu_peak_upper: float
    mu_peak_lower: float
    mu_peak_frequency: float
    controller: control.StateSpace
    controller_order: int
    plant_order: int
    d_orders: list
    d_fits: list
    mu: MuFrequencyResponse
    time: float
    hinf_info: dict = field(default_factory=dict, repr=False)


@dataclass
class DKIterationResult:
    """Result of :func:`dk_iteration`.

    Attributes
    ----------
    controller : control.StateSpace
        Controller of the best iterate (smallest peak mu upper bound), ``u = K y``.
    best_iteration : int
    mu_peak : float
        Its peak mu upper bound on the grid (D-K structure).
    history : list of DKIterationRecord
    mu : MuFrequencyResponse
        Final mu curves of the best controller for the *true* structure
        (identical to the D-K structure's when all blocks are full).
    closed_loop : control.StateSpace
        ``F_l(P, K)`` on the unscaled plant.
    scaled_plant : control.StateSpace
        The plant of the best iterate's K-step.
    omega : ndarray
    termination : str
        Why the iteration stopped.
    """

    controller: control.StateSpace
    best_iteration: int
    mu_peak: float
    history: list
    mu: MuFrequencyResponse
    closed_loop: control.StateSpace
    scaled_plant: control.StateSpace
    omega: np.ndarray
    termination: str
    info: dict = field(default_factory=dict)


def _orders_per_block(d_order, n_fit):
    if np.isscalar(d_order):
        orders = [d_order] * n_fit
    else:
        orders = list(d_order)
        if len(orders) != n_fit:
            raise ConfigError(f"dk_iteration: d_order has {len(orders)} entries, expected {n_fit} "
                              "(one per block of the D-K structure except the normalized last block)")
    for o in orders:
        if int(o) != o or o < 0:
            raise ConfigError(f"dk_iteration: D-scale orders must be nonnegative integers, got {d_order}")
    return [int(o) for o in orders]


def dk_iteration(P, blocks: BlockStructure, nmeas: int, ncon: int, *, omega=None, d_order=1,
                 max_iter: int = 4, rtol: float = 0.01, stop_below: float | None = None,
                 fit_weight: str = "mu", fit_options: dict | None = None, hinf_options: dict | None = None,
                 mu_options: dict | None = None, final_analysis: bool = True) -> DKIterationResult:
    """mu-synthesis by D-K iteration (thesis 3.6.1).

    Parameters
    ----------
    P : control.StateSpace
        Generalized plant, inputs ``[w, u]``, outputs ``[z, y]``; ``w`` and ``z``
        are the perturbation channels ordered as ``blocks`` (performance block
        included, usually last), ``u`` the last ``ncon`` inputs, ``y`` the last
        ``nmeas`` outputs (python-control ``hinfsyn`` convention, ``u = K y``).
    blocks : BlockStructure
        Structure of ``F_l(P, K)`` (uncertainty blocks and the performance block).
    nmeas, ncon : int
    omega : array_like, optional
        Frequency grid of the mu analysis and the D fit (default
        :func:`default_frequency_grid`, 60 points).  The cost of each iteration
        is one ``hinfsyn_lmi`` call plus ``len(omega)`` mu computations.
    d_order : int or sequence of int
        Order of every fitted ``d_i(s)``, or one order per block of the D-K
        structure except the last (normalized to 1).
    max_iter : int
        Maximum number of K-steps (iteration 1 is the plain H-infinity design).
    rtol : float
        Stop when the peak mu upper bound decreases by less than ``rtol``
        (relative) with respect to the best so far.
    stop_below : float, optional
        Stop as soon as the peak mu upper bound is below this value (e.g. 1).
    fit_weight : {"mu", "uniform"}
        Weights of the D fit: the mu upper bound at each frequency (default; the
        fit matters where mu is large) or uniform.
    fit_options : dict, optional
        Keyword arguments of :func:`fit_dscale` (``root_decades``, ``n_starts``, ``seed``).
    hinf_options : dict, optional
        Keyword arguments of :func:`~lmicontrol.synthesis.hinf_lmi.hinfsyn_lmi`.
    mu_options : dict, optional
        Keyword arguments of :func:`~lmicontrol.analysis.mu.mu_bounds`.
    final_analysis : bool
        Recompute the mu curves of the best controller with the true structure
        (only differs when ``blocks`` has repeated scalar blocks).

    Returns
    -------
    DKIterationResult

    Raises
    ------
    ConfigError
        Inconsistent dimensions or options.
    SynthesisError
        The first (unscaled) K-step failed.  A failure in a later K-step stops
        the iteration (recorded in ``termination``) and the best iterate is returned.
    VerificationError
        A controller does not stabilize the unscaled plant.
    """
    P = control.ss(P)
    if not isinstance(blocks, BlockStructure):
        raise ConfigError("dk_iteration: blocks must be a BlockStructure")
    pp = partition_plant(P, nmeas, ncon)
    if pp["m1"] != blocks.n_w or pp["p1"] != blocks.n_z:
        raise ConfigError(f"dk_iteration: P has {pp['m1']} perturbation inputs and {pp['p1']} perturbation "
                          f"outputs, but {blocks!r} needs {blocks.n_w} and {blocks.n_z}")
    if int(max_iter) != max_iter or max_iter < 1:
        raise ConfigError(f"dk_iteration: max_iter must be a positive integer, got {max_iter}")
    if fit_weight not in ("mu", "uniform"):
        raise ConfigError(f"dk_iteration: fit_weight must be 'mu' or 'uniform', got {fit_weight!r}")
    dk_blocks = _dk_structure(blocks)
    orders = _orders_per_block(d_order, len(dk_blocks) - 1)
    omega = default_frequency_grid(P) if omega is None else np.atleast_1d(np.asarray(omega, float))
    if np.any(omega <= 0):
        raise ConfigError("dk_iteration: omega must be positive (the D fit is done on a log scale)")
    hinf_options = dict(hinf_options or {})
    mu_options = dict(mu_options or {})
    fit_options = dict(fit_options or {})

    history: list[DKIterationRecord] = []
    dfits: list = [None] * len(dk_blocks)
    Pk = P
    best = None
    termination = f"max_iter = {max_iter} reached"
    for it in range(1, int(max_iter) + 1):
        t0 = time.perf_counter()
        # K-step (steps 2 and 6): H-infinity synthesis on the D-scaled plant
        try:
            res = hinfsyn_lmi(Pk, nmeas, ncon, **hinf_options)
        except SynthesisError as exc:
            if it == 1:
                raise
            termination = f"K-step of iteration {it} failed: {type(exc).__name__}: {exc}"
            break
        K = res.controller
        ver = verify_controller(P, K, nmeas, ncon, None, raise_on_failure=False)
        if not ver["stable"]:
            raise VerificationError(
                f"dk_iteration: the controller of iteration {it} does not stabilize the unscaled plant "
                f"(spectral abscissa {ver['spectral_abscissa']:.3g}) although the scaled loop was verified; "
                "the D-scale realization is probably ill-conditioned -- try a lower d_order.")
        N = closed_loop(P, K, nmeas, ncon)
        # mu analysis (step 3)
        mu = mu_frequency_response(N, omega, dk_blocks, **mu_options)
        rec = DKIterationRecord(
            iteration=it, gamma=float(res.gamma), mu_peak_upper=mu.peak_upper, mu_peak_lower=mu.peak_lower,
            mu_peak_frequency=mu.peak_frequency, controller=K, controller_order=int(res.order),
            plant_order=int(Pk.nstates), d_orders=[0 if f is None else f.order for f in dfits],
            d_fits=list(dfits), mu=mu, time=0.0,
            hinf_info=dict(gamma_lmi=res.gamma_lmi, verified_norm=res.verified_norm,
                           time_total=res.info.get("time_total")))
        history.append(rec)
        improved = best is None or rec.mu_peak_upper < best[0].mu_peak_upper * (1 - rtol)
        if best is None or rec.mu_peak_upper < best[0].mu_peak_upper:
            best = (rec, Pk)
        if stop_below is not None and rec.mu_peak_upper < stop_below:
            termination = f"peak mu upper bound {rec.mu_peak_upper:.4g} < stop_below = {stop_below:g}"
            rec.time = time.perf_counter() - t0
            break
        if not improved:
            termination = (f"peak mu upper bound did not improve by rtol = {rtol:g} at iteration {it} "
                           f"({rec.mu_peak_upper:.4g} vs best {best[0].mu_peak_upper:.4g})")
            rec.time = time.perf_counter() - t0
            break
        if it == max_iter:
            rec.time = time.perf_counter() - t0
            break
        # D-step (steps 4 and 5): fit |d_i(j w)| (last block normalized to 1) and scale the plant
        dmag = mu.dscale_magnitudes()
        weight = mu.upper if fit_weight == "mu" else np.ones_like(omega)
        weight = np.where(weight > 0, weight, 0.0)
        if not np.any(weight > 0):
            weight = np.ones_like(omega)
        dfits = [fit_dscale(omega, dmag[:, i], orders[i], weight=weight, **fit_options) for i in range(len(dk_blocks) - 1)]
        dfits.append(None)
        Pk = scale_plant(P, dk_blocks, dfits, nmeas, ncon)
        rec.time = time.perf_counter() - t0

    brec, bplant = best
    mu_final = brec.mu
    if final_analysis and dk_blocks is not blocks:
        mu_final = mu_frequency_response(closed_loop(P, brec.controller, nmeas, ncon), omega, blocks,
                                         **mu_options)
    return DKIterationResult(controller=brec.controller, best_iteration=brec.iteration,
                             mu_peak=brec.mu_peak_upper, history=history, mu=mu_final,
                             closed_loop=closed_loop(P, brec.controller, nmeas, ncon),
                             scaled_plant=bplant, omega=omega, termination=termination,
                             info=dict(dk_blocks=dk_blocks, d_orders=orders))
