"""mu-synthesis by D-K iteration (thesis section 3.6.1, steps 1-7).

The iteration alternates (thesis 3.6.1)

    min_K ( min_{D in D} || D F_l(P, K) D^-1 ||_inf )

between a **K-step** (H-infinity synthesis on the D-scaled plant
``D_L(s) P D_R(s)^-1``) and a **D-step** (mu analysis of the closed loop
``N = F_l(P, K)`` on a frequency grid, then a fit of every frequency-dependent
D-scale magnitude ``|d_i(j w)|`` by a stable, minimum-phase real-rational
``d_i(s)``).  Steps of the thesis:

1. model the plant ``P`` (inputs ``[w, u]``, outputs ``[z, y]``; ``w``/``z`` ordered
   as the blocks of the structure, the last block usually the performance block);
2. K-step on the unscaled plant (iteration 1 = the plain H-infinity design);
3. mu analysis of ``F_l(P, K)``, D-scales saved per frequency;
4. fit ``d_i(s)`` of order ``d_order`` to ``|d_i(j w)|`` (:func:`fit_dscale`), the
   data optionally clipped to a range relative to the last block
   (``DKOptions.dscale_range``);
5. absorb ``D_L(s) = diag(d_i(s) I_{n_z,i})`` and ``D_R(s)^-1 = diag(d_i(s)^-1 I_{n_w,i})``
   into the plant (:func:`scale_plant`): the plant, and hence the full-order
   controller, grows by ``sum_i order_i (n_z,i + n_w,i)`` states -- "twice the
   number of states in D(s)" of the thesis for square blocks;
6. K-step on the scaled plant;
7. back to 3, for a fixed number of iterations (``rtol = None``; the iteration
   is not monotone) or until the peak mu upper bound fails to improve by
   ``rtol``; the best iterate (smallest peak mu upper bound) is returned.

K-steps (:class:`DKOptions`, ``kstep``): the two-Riccati formulas (SLICOT SB10FD
in a verified gamma bisection, :func:`riccati_kstep`, as the mu-Toolbox's
``dkit``), the LMI kernel :func:`lmi_kstep` (``hinfsyn_lmi``, for plants that
violate the Riccati assumptions), ``"auto"`` (Riccati, LMI fallback) or any
callable; every K-step has a wall-clock time limit and the method that produced
each controller is logged.  The bisection of the next K-step starts from the
norm of the current controller on the new scaled plant (an achievable level).

Blocks.  The D-step uses scalar scalings ``d_i(s) I``: a structure with repeated
scalar blocks ``delta I_r`` is replaced for the iteration by ``r`` independent
1x1 blocks (the "uncorrelated" approximation of thesis 3.6.1, a subset of the
exact full Hermitian D-set, so every bound stays valid), and real blocks are
treated as complex (as the thesis did).  The final analysis of the best
controller is repeated with the *true* structure (full ``D_i``).

Guarantees checked on every iterate: every controller is verified by its
K-step on the scaled plant (stable closed loop, norm by AB13DD at most gamma);
the closed loop on the *unscaled* plant is checked internally stable
(:func:`~lmicontrol.analysis.verify.closed_loop_stability`, balanced
controller); and, because ``F_l(D_L P D_R^-1, K) = D_L F_l(P, K) D_R^-1`` and the
fitted ``D(j w)`` is an admissible constant scaling at every frequency, the mu
upper bound of the closed loop is below the K-step level ``gamma`` at every
frequency (fitting errors and the clip only make ``gamma`` larger than the
previous mu peak, never invalidate the bound).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Sequence

import numpy as np
import scipy.optimize as sopt
from scipy.special import expit
import control

from ..errors import ConfigError, SolverError, SynthesisError, VerificationError
from ..reproducibility import on_fresh_thread
from ..analysis.mu import BlockStructure, MuFrequencyResponse, mu_frequency_response
from ..analysis.norms import hinf_norm
from ..analysis.verify import balance_realization, closed_loop, closed_loop_stability, partition_plant
from .hinf_lmi import HinfLmiOptions, HinfSynthesisResult, hinfsyn_lmi
from .riccati import RiccatiAssumptionError, RiccatiOptions, hinfsyn_riccati_bisection

__all__ = ["fit_dscale", "DScaleFit", "DFitOptions", "scale_plant", "dk_iteration", "DKOptions",
           "DKIterationRecord", "DKIterationResult", "default_frequency_grid", "riccati_kstep", "lmi_kstep",
           "KSTEP_METHODS", "kstep_callable"]


# ===================================================================================== D fitting
@dataclass
class DFitOptions:
    """Options of :func:`fit_dscale`.

    Attributes
    ----------
    sections : {"auto", "real", "quadratic"}
        Factors of the numerator and denominator of ``d(s)``: real first-order
        sections ``s + w_i`` ("real"), damped quadratics ``s^2 + 2 zeta w_n s + w_n^2``
        with ``zeta_min <= zeta <= 1`` (plus one real section for odd orders,
        "quadratic"), or the better fit of every combination of the two for
        numerator and denominator ("auto").
    zeta_min : float
        Smallest damping of a quadratic section (sharper resonances make the
        scaled plant lightly damped).
    root_decades : float
        Every pole and zero magnitude (``w_i``, ``w_n``) stays within
        ``root_decades`` decades of the frequency grid (0: inside the grid).
    n_starts, seed : int
        Seeded random starts of the local least-squares fit (plus a log-spaced start).
    """

    sections: str = "auto"
    zeta_min: float = 0.05
    root_decades: float = 0.0
    n_starts: int = 12
    seed: int = 0

    def __post_init__(self):
        if self.sections not in ("auto", "real", "quadratic"):
            raise ConfigError(f"DFitOptions: sections must be 'auto', 'real' or 'quadratic', got {self.sections!r}")
        if not 0 < self.zeta_min <= 1:
            raise ConfigError(f"DFitOptions: zeta_min must be in (0, 1], got {self.zeta_min}")
        if self.root_decades < 0 or int(self.n_starts) != self.n_starts or self.n_starts < 0:
            raise ConfigError("DFitOptions: root_decades and n_starts must be nonnegative")


@dataclass
class DScaleFit:
    """A fitted D-scale ``d(s)`` (stable, minimum phase, biproper, positive DC gain).

    Attributes
    ----------
    tf : control.TransferFunction
        ``d(s)``; poles and zeros in the open left half plane, with magnitudes
        inside the fit's frequency range (``DFitOptions.root_decades``).
    order : int
    rms_log10_error : float
        Weighted RMS of ``log10 |d(j w)| - log10 |d_data|`` on the grid.
    max_log10_error : float
    layout : tuple
        Section kinds of numerator and denominator (``"r"`` real, ``"q"`` quadratic).
    """

    tf: control.TransferFunction
    order: int
    rms_log10_error: float
    max_log10_error: float
    layout: tuple = ()

    @property
    def inverse(self) -> control.TransferFunction:
        """``1 / d(s)`` (stable, since ``d`` is minimum phase)."""
        num, den = self.tf.num[0][0], self.tf.den[0][0]
        return control.tf(den, num)

    @property
    def roots(self) -> np.ndarray:
        """Zeros and poles of ``d(s)`` (all in the open left half plane)."""
        return np.concatenate([np.roots(np.atleast_1d(self.tf.num[0][0])),
                               np.roots(np.atleast_1d(self.tf.den[0][0]))])

    def magnitude(self, omega) -> np.ndarray:
        return np.abs(np.asarray(self.tf(1j * np.asarray(omega, float))).ravel())


def _layouts(order, sections):
    """Candidate section layouts of one polynomial of the given order."""
    real = ("r",) * order
    quad = ("q",) * (order // 2) + ("r",) * (order % 2)
    if sections == "real":
        return [real]
    if sections == "quadratic":
        return [quad]
    return [real] if real == quad else [real, quad]


def _n_params(layout):
    return sum(2 if k == "q" else 1 for k in layout)


def _poly(p, layout):
    """Monic Hurwitz polynomial: ``s + e^c`` per real section, ``s^2 + 2 z e^a s + e^2a`` per quadratic."""
    poly, i = np.array([1.0]), 0
    for k in layout:
        if k == "q":
            wn, z = np.exp(p[i]), p[i + 1]
            poly = np.polymul(poly, [1.0, 2 * z * wn, wn * wn]); i += 2
        else:
            poly = np.polymul(poly, [1.0, np.exp(p[i])]); i += 1
    return poly


def _log_mag(p, layout, s):
    out, i = np.zeros(s.shape), 0
    for k in layout:
        if k == "q":
            wn, z = np.exp(p[i]), p[i + 1]
            out += np.log(np.abs(s * s + 2 * z * wn * s + wn * wn)); i += 2
        else:
            out += np.log(np.abs(s + np.exp(p[i]))); i += 1
    return out


def _log_mag_jac(p, layout, w2):
    """``log|poly(j w)|`` of :func:`_log_mag` and its derivatives (columns) with respect to ``p``,
    from ``w2 = w^2``: real section ``log|j w + a| = log(w^2 + a^2) / 2`` with ``a = e^c``; quadratic
    ``log|wn^2 - w^2 + 2 j zeta wn w| = log Q / 2``, ``Q = (wn^2 - w^2)^2 + 4 zeta^2 wn^2 w^2``."""
    out = np.zeros(w2.shape)
    jac = np.empty((w2.size, _n_params(layout)))
    i = 0
    for k in layout:
        if k == "q":
            wn2, z = np.exp(2.0 * p[i]), p[i + 1]
            r = wn2 - w2
            Q = r * r + 4.0 * z * z * wn2 * w2
            out += 0.5 * np.log(Q)
            jac[:, i] = (2.0 * r * wn2 + 4.0 * z * z * wn2 * w2) / Q       # d/d log wn
            jac[:, i + 1] = 4.0 * z * wn2 * w2 / Q                          # d/d zeta
            i += 2
        else:
            a2 = np.exp(2.0 * p[i])
            out += 0.5 * np.log(w2 + a2)
            jac[:, i] = a2 / (w2 + a2)                                      # d/d log a
            i += 1
    return out, jac


def _bounds(layout, lb_f, ub_f, zeta_min):
    lb, ub = [], []
    for k in layout:
        if k == "q":
            lb += [lb_f, zeta_min]; ub += [ub_f, 1.0]
        else:
            lb.append(lb_f); ub.append(ub_f)
    return lb, ub


def _start(layout, logfreqs, zetas):
    p, j = [], 0
    for k in layout:
        p += [logfreqs[j], zetas[j]] if k == "q" else [logfreqs[j]]
        j += 1
    return p


def fit_dscale(omega, magnitude, order: int, *, weight=None, options: DFitOptions | None = None) -> DScaleFit:
    """Fit a stable, minimum-phase real-rational ``d(s)`` of given order to ``|d(j w)|`` data (thesis 3.6.1, step 4).

    Method: nonlinear least squares (``scipy.optimize.least_squares``) on the
    log-magnitude,

        min  sum_k weight_k ( log|d(j w_k)| - log magnitude_k )^2,

    with ``d(s) = g prod(num sections) / prod(den sections)``, each section a
    real ``s + w_i`` or a quadratic ``s^2 + 2 zeta w_n s + w_n^2`` with
    ``zeta_min <= zeta <= 1`` (:class:`DFitOptions`).  Every parameter value
    in the bounds gives a Hurwitz section whose roots have magnitude ``w_i`` or
    ``w_n`` inside the frequency range, so ``d`` and ``1/d`` are stable, minimum
    phase and biproper, and no root runs off the grid.  (An undamped-ratio
    quadratic ``s^2 + a s + b`` splits into real roots far off the grid, e.g.
    ``-4000`` and ``-2.6e-10`` on the manipulator, which makes the scaled plant
    practically marginal.)  The bounds are imposed by the change of variables
    ``p = lb + (ub - lb) / (1 + e^-t)``, so the problem in ``t`` is unconstrained
    and solved by MINPACK's Levenberg-Marquardt (``method="lm"``) with the analytic
    Jacobian of the log-magnitudes.  The fit is started from a log-spaced and
    ``n_starts`` seeded random section frequencies; the best local solution
    over the candidate layouts is kept.  ``order = 0`` gives the weighted
    geometric mean.  (The mu-Toolbox's ``fitmag`` does a linear fit of
    ``|d|^2`` followed by spectral factorization; this direct log-magnitude fit
    stays minimum phase by construction.)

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
    options : DFitOptions, optional

    Returns
    -------
    DScaleFit
    """
    # on a new thread: scipy's MINPACK gives stack-layout-dependent results (see on_fresh_thread)
    return on_fresh_thread(_fit_dscale, omega, magnitude, order, weight=weight, options=options)


def _fit_dscale(omega, magnitude, order, *, weight=None, options=None) -> DScaleFit:
    opt = options or DFitOptions()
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
    w2 = omega * omega

    def errors(e):
        e = e / np.log(10)
        return float(np.sqrt(np.sum(sw ** 2 * e ** 2) / np.sum(sw ** 2))), float(np.max(np.abs(e)))

    if order == 0:
        g = float(np.exp(np.sum(sw ** 2 * y) / np.sum(sw ** 2)))
        return DScaleFit(control.tf([g], [1.0]), 0, *errors(np.log(g) - y), layout=((), ()))

    lo_w, hi_w = omega.min(), omega.max()
    lb_f, ub_f = np.log(lo_w * 10.0 ** -opt.root_decades), np.log(hi_w * 10.0 ** opt.root_decades)
    rng = np.random.default_rng(opt.seed)
    k = order
    rand = [(np.sort(rng.uniform(np.log(lo_w), np.log(hi_w), k)), np.sort(rng.uniform(np.log(lo_w), np.log(hi_w), k)),
             rng.uniform(opt.zeta_min, 1.0, k), rng.uniform(opt.zeta_min, 1.0, k)) for _ in range(opt.n_starts)]
    flat = np.linspace(np.log(lo_w), np.log(hi_w), k + 2)[1:-1]
    zeta0 = np.full(k, max(opt.zeta_min, 0.7))
    best = None
    for ln in _layouts(order, opt.sections):
        for ld in _layouts(order, opt.sections):
            nn = _n_params(ln)
            lbn, ubn = _bounds(ln, lb_f, ub_f, opt.zeta_min)
            lbd, ubd = _bounds(ld, lb_f, ub_f, opt.zeta_min)
            lb = np.array([-np.inf] + lbn + lbd); ub = np.array([np.inf] + ubn + ubd)
            # bounded parameters p = lb + (ub - lb) sigmoid(t) (p[0], the log gain, is free): an
            # unconstrained problem for MINPACK's Levenberg-Marquardt with the analytic Jacobian
            span = np.where(np.isfinite(ub), ub - lb, 1.0)
            low = np.where(np.isfinite(lb), lb, 0.0)

            def to_p(t, low=low, span=span):
                p = low + span * expit(t)
                p[0] = t[0]
                return p

            def resid_p(p, ln=ln, ld=ld, nn=nn):
                return sw * (p[0] + _log_mag_jac(p[1:1 + nn], ln, w2)[0] - _log_mag_jac(p[1 + nn:], ld, w2)[0] - y)

            def resid(t, resid_p=resid_p, to_p=to_p):
                return resid_p(to_p(t))

            def jac(t, ln=ln, ld=ld, nn=nn, to_p=to_p, span=span):
                p = to_p(t)
                sig = expit(t)
                dp = span * sig * (1.0 - sig)
                dp[0] = 1.0
                J = np.empty((w2.size, t.size))
                J[:, 0] = sw
                J[:, 1:1 + nn] = sw[:, None] * _log_mag_jac(p[1:1 + nn], ln, w2)[1]
                J[:, 1 + nn:] = -sw[:, None] * _log_mag_jac(p[1 + nn:], ld, w2)[1]
                return J * dp[None, :]

            starts = [(flat, flat, zeta0, zeta0)] + rand
            for fz, fp, zz, zp in starts:
                pz, pp = _start(ln, fz, zz), _start(ld, fp, zp)
                t0 = np.array([0.0] + pz + pp)
                t0[0] = np.sum(sw ** 2 * (y - _log_mag(pz, ln, s) + _log_mag(pp, ld, s))) / np.sum(sw ** 2)
                frac = np.clip((t0 - low) / span, 1e-6, 1.0 - 1e-6)
                t0[1:] = np.log(frac[1:] / (1.0 - frac[1:]))
                r = sopt.least_squares(resid, t0, jac=jac, method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12,
                                       max_nfev=500)
                if best is None or r.cost < best[0].cost - 1e-14:
                    best = (r, ln, ld, resid_p, to_p)
    r, ln, ld, resid, to_p = best
    p = to_p(r.x)
    nn = _n_params(ln)
    num = np.exp(p[0]) * _poly(p[1:1 + nn], ln)
    den = _poly(p[1 + nn:], ld)
    e = resid(p) / np.where(sw > 0, sw, 1.0)
    return DScaleFit(control.tf(num, den), order, *errors(e), layout=(ln, ld))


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


#: K-step methods accepted by :class:`DKOptions` (``kstep``).
KSTEP_METHODS = ("auto", "riccati", "lmi")


@dataclass
class DKOptions:
    """Options of :func:`dk_iteration`.

    Attributes
    ----------
    d_order : int or tuple of int
        Order of every fitted ``d_i(s)``, or one order per block of the D-K
        structure except the last (normalized to 1).
    max_iter : int
        Number of K-steps (iteration 1 is the plain H-infinity design).
    rtol : float or None
        Stop when the peak mu upper bound decreases by less than ``rtol``
        (relative) with respect to the best so far; ``None`` runs all
        ``max_iter`` iterations (the iteration is not monotone) and keeps the best.
    stop_below : float, optional
        Stop as soon as the peak mu upper bound is below this value.
    dscale_range : (float, float) or None
        Clip the D-scale data ``|d_i(j w)|`` (relative to the last block, ``d = 1``)
        to this range before the fit.  Any positive ``D`` is admissible, so the mu
        bounds stay valid; the clip only keeps the fitted scalings (and the
        scaled plant) well conditioned where the optimal ``D`` is not unique.
    fit_weight : {"mu", "uniform"}
        Weights of the D fit: the mu upper bound at each frequency (raised to
        ``fit_weight_power``) or uniform.
    fit_weight_power : float
        Exponent of the mu weight (larger: the fit follows the data near the mu peak more closely).
    fit : DFitOptions
        Options of :func:`fit_dscale`.
    kstep : {"auto", "riccati", "lmi"} or callable
        K-step: ``"riccati"`` -- :func:`~lmicontrol.synthesis.riccati.hinfsyn_riccati_bisection`
        (SLICOT SB10FD, verified bisection); ``"lmi"`` --
        :func:`~lmicontrol.synthesis.hinf_lmi.hinfsyn_lmi`; ``"auto"`` -- Riccati,
        and the LMI kernel when a Riccati assumption fails (``D12``/``D21`` rank,
        imaginary-axis zeros) or no level is achieved.  A callable is called as
        ``kstep(P_scaled, nmeas, ncon, gamma_hint=..., time_limit=...)`` and must
        return a :class:`~lmicontrol.synthesis.hinf_lmi.HinfSynthesisResult` whose
        ``info["method"]`` names the method.
    kstep_time_limit : float or None
        Wall-clock limit (s) of every K-step (Riccati: checked between SB10FD calls;
        LMI: run in a forked process that is terminated on expiry).
    riccati : RiccatiOptions
    lmi : HinfLmiOptions
        Options of ``hinfsyn_lmi`` for the LMI K-step.
    mu_options : dict
        Keyword arguments of :func:`~lmicontrol.analysis.mu.mu_bounds`.
    final_analysis : bool
        Recompute the mu curves of the best controller with the true structure
        (only differs when ``blocks`` has repeated scalar blocks).
    dstep : object, optional
        A replacement D-step (e.g. :class:`~lmicontrol.synthesis.dg_scaling.DGStep`,
        the D-G step of mixed-mu synthesis): ``dstep.analysis(N, omega)`` returns
        the analysis of the closed loop (``peak_upper``, ``peak_lower``,
        ``peak_frequency``, ``upper``) and ``dstep.scaled_plant(P, analysis,
        omega, nmeas, ncon)`` the next K-step's plant and its fits.  None: the
        complex D-step above.
    """

    d_order: object = 1
    max_iter: int = 4
    rtol: float | None = 0.01
    stop_below: float | None = None
    dscale_range: tuple | None = None
    fit_weight: str = "mu"
    fit_weight_power: float = 1.0
    fit: DFitOptions = field(default_factory=DFitOptions)
    kstep: object = "auto"
    kstep_time_limit: float | None = 60.0
    riccati: RiccatiOptions = field(default_factory=RiccatiOptions)
    lmi: HinfLmiOptions = field(default_factory=HinfLmiOptions)
    mu_options: dict = field(default_factory=dict)
    final_analysis: bool = True
    dstep: object = None

    def __post_init__(self):
        if int(self.max_iter) != self.max_iter or self.max_iter < 1:
            raise ConfigError(f"DKOptions: max_iter must be a positive integer, got {self.max_iter}")
        if self.fit_weight not in ("mu", "uniform"):
            raise ConfigError(f"DKOptions: fit_weight must be 'mu' or 'uniform', got {self.fit_weight!r}")
        if not callable(self.kstep) and self.kstep not in KSTEP_METHODS:
            raise ConfigError(f"DKOptions: kstep must be one of {KSTEP_METHODS} or a callable, got {self.kstep!r}")
        if self.dscale_range is not None:
            lo, hi = (float(v) for v in self.dscale_range)
            if not 0 < lo < hi < np.inf:
                raise ConfigError(f"DKOptions: dscale_range must be (lo, hi) with 0 < lo < hi, got {self.dscale_range}")
            self.dscale_range = (lo, hi)
        if self.kstep_time_limit is not None and not self.kstep_time_limit > 0:
            raise ConfigError(f"DKOptions: kstep_time_limit must be positive or None, got {self.kstep_time_limit}")

    @classmethod
    def from_config(cls, section: dict) -> "DKOptions":
        """Options from a config section such as ``designs/manip_mu/dk``.

        Keys (all optional): ``d_order``, ``iterations`` (fixed count: ``max_iter``
        with ``rtol = None``) or ``max_iter``/``rtol``, ``dscale_range``,
        ``kstep``, ``kstep_time_limit``, ``gamma_rtol`` (Riccati bisection),
        ``fit`` (a dict of :class:`DFitOptions` fields).
        """
        sec = dict(section or {})
        known = {"d_order", "iterations", "max_iter", "rtol", "dscale_range", "kstep", "kstep_time_limit",
                 "gamma_rtol", "fit", "omega"}
        extra = set(sec) - known
        if extra:
            raise ConfigError(f"DKOptions.from_config: unknown keys {sorted(extra)} (known: {sorted(known)})")
        kw = {}
        if "d_order" in sec:
            kw["d_order"] = sec["d_order"] if np.isscalar(sec["d_order"]) else tuple(sec["d_order"])
        if "iterations" in sec:
            kw["max_iter"], kw["rtol"] = int(sec["iterations"]), None
        for k in ("max_iter", "rtol", "kstep", "kstep_time_limit"):
            if k in sec:
                kw[k] = sec[k]
        if "dscale_range" in sec:
            kw["dscale_range"] = None if sec["dscale_range"] is None else tuple(sec["dscale_range"])
        if "gamma_rtol" in sec:
            kw["riccati"] = RiccatiOptions(gamma_rtol=float(sec["gamma_rtol"]))
        if "fit" in sec:
            kw["fit"] = DFitOptions(**sec["fit"])
        return cls(**kw)


@dataclass
class DKIterationRecord:
    """One D-K iteration.

    Attributes
    ----------
    iteration : int
        1-based; iteration 1 is the plain H-infinity design (``D = I``).
    gamma : float
        Level of the K-step for ``||D_L F_l(P, K) D_R^-1||_inf`` (scaled plant of
        this iteration): the SB10FD level (Riccati) or the certified LMI level.
    mu_peak_upper, mu_peak_lower, mu_peak_frequency : float
        Peak over the grid of the mu bounds of ``F_l(P, K)`` (D-K structure) and the
        frequency of the upper peak.
    controller : control.StateSpace
        Balanced realization (TB01ID) of the K-step's controller.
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
        Wall time of the iteration (K-step, mu analysis, D fit), s.
    kstep_method : str
        Which method produced the controller (``info["method"]`` of the K-step).
    kstep_time : float
        Wall time of the K-step alone (s).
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
    kstep_method: str = ""
    kstep_time: float = 0.0

    def log(self) -> dict:
        """Plain-data summary (for JSON): iteration, gamma, verified norm, mu peak, K-step method, times."""
        return dict(iteration=self.iteration, gamma=float(self.gamma),
                    verified_norm=float(self.hinf_info.get("verified_norm", np.nan)),
                    mu_peak=float(self.mu_peak_upper), mu_peak_lower=float(self.mu_peak_lower),
                    mu_peak_frequency=float(self.mu_peak_frequency), kstep_method=self.kstep_method,
                    kstep_time=float(self.kstep_time), time=float(self.time),
                    controller_order=int(self.controller_order), d_orders=[int(o) for o in self.d_orders])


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
    info : dict
        ``dk_blocks``, ``d_orders``, ``options``, ``failures`` (K-steps that failed
        and were skipped), ``time_total``.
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

    def log(self) -> list:
        """Per-iteration plain-data log (:meth:`DKIterationRecord.log`), e.g. for ``summary.json``."""
        return [h.log() for h in self.history]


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


# ----------------------------------------------------------------------------- K-steps
def _run_with_time_limit(fn, time_limit):
    """Run ``fn()`` (returning picklable data) in a forked process; SolverError after ``time_limit`` s."""
    import multiprocessing as mp
    ctx = mp.get_context("fork")
    q = ctx.Queue()

    def work(q):
        try:
            q.put(("ok", fn()))
        except Exception as exc:  # noqa: BLE001 - reported to the parent
            q.put(("err", (type(exc).__name__, str(exc))))

    proc = ctx.Process(target=work, args=(q,), daemon=True)
    proc.start()
    try:
        kind, payload = q.get(timeout=time_limit)
    except Exception:  # queue.Empty: time limit reached
        proc.terminate()
        proc.join(1.0)
        raise SolverError(f"K-step did not return within the time limit of {time_limit:g} s "
                          "(raise kstep_time_limit or use another K-step)") from None
    proc.join(1.0)
    if kind == "err":
        name, msg = payload
        cls = {"InfeasibleError": SynthesisError, "SolverError": SolverError,
               "VerificationError": VerificationError}.get(name, SynthesisError)
        raise cls(f"{name}: {msg}")
    return payload


def lmi_kstep(P, nmeas: int, ncon: int, *, gamma_hint=None, time_limit=None,
              options: HinfLmiOptions | None = None) -> HinfSynthesisResult:
    """K-step by the LMI kernel :func:`~lmicontrol.synthesis.hinf_lmi.hinfsyn_lmi` (Gahinet-Apkarian, (3.5.1)-(3.5.8)).

    With ``time_limit`` the solve runs in a forked process that is terminated
    on expiry (SolverError).  ``gamma_hint`` is not used (the LMI bisection
    brackets itself).
    """
    t0 = time.perf_counter()
    if time_limit is None:
        res = hinfsyn_lmi(P, nmeas, ncon, options=options)
    else:
        def job():
            r = hinfsyn_lmi(P, nmeas, ncon, options=options)
            K = r.controller
            return (np.asarray(K.A), np.asarray(K.B), np.asarray(K.C), np.asarray(K.D), float(r.gamma),
                    float(r.gamma_lmi), float(r.verified_norm), len(r.info.get("solver_steps", [])))
        a, b, c, d, g, g_lmi, vn, nsteps = _run_with_time_limit(job, time_limit)
        K = control.ss(a, b, c, d)
        res = HinfSynthesisResult(controller=K, gamma=g, gamma_lmi=g_lmi, order=int(K.nstates), verified_norm=vn,
                                  closed_loop=closed_loop(P, K, nmeas, ncon), info=dict(n_solver_steps=nsteps))
    res.info["method"] = "lmi (hinfsyn_lmi)"
    res.info.setdefault("time_total", time.perf_counter() - t0)
    return res


def riccati_kstep(P, nmeas: int, ncon: int, *, gamma_hint=None, time_limit=None,
                  options: RiccatiOptions | None = None) -> HinfSynthesisResult:
    """K-step by :func:`~lmicontrol.synthesis.riccati.hinfsyn_riccati_bisection` (SB10FD, verified bisection)."""
    opt = replace(options or RiccatiOptions(), time_limit=time_limit)
    return hinfsyn_riccati_bisection(P, nmeas, ncon, opt, gamma_hint=gamma_hint)


def _kstep_callable(opt: DKOptions):
    if callable(opt.kstep):
        return opt.kstep

    def ric(P, nmeas, ncon, *, gamma_hint=None, time_limit=None):
        return riccati_kstep(P, nmeas, ncon, gamma_hint=gamma_hint, time_limit=time_limit, options=opt.riccati)

    def lmi(P, nmeas, ncon, *, gamma_hint=None, time_limit=None):
        return lmi_kstep(P, nmeas, ncon, gamma_hint=gamma_hint, time_limit=time_limit, options=opt.lmi)

    def auto(P, nmeas, ncon, *, gamma_hint=None, time_limit=None):
        t0 = time.perf_counter()
        try:
            return ric(P, nmeas, ncon, gamma_hint=gamma_hint, time_limit=time_limit)
        except (RiccatiAssumptionError, SolverError, VerificationError) as exc:
            left = None if time_limit is None else time_limit - (time.perf_counter() - t0)
            if left is not None and left <= 0:
                raise
            res = lmi(P, nmeas, ncon, gamma_hint=gamma_hint, time_limit=left)
            res.info["method"] = f"lmi (hinfsyn_lmi; Riccati failed: {type(exc).__name__})"
            res.info["riccati_failure"] = str(exc)
            return res

    return {"riccati": ric, "lmi": lmi, "auto": auto}[opt.kstep]


def kstep_callable(opt: DKOptions):
    """The K-step callable ``kstep(P, nmeas, ncon, *, gamma_hint, time_limit)`` that ``opt.kstep`` names."""
    return _kstep_callable(opt)


def _scaled_norm(Pk, K, nmeas, ncon):
    """``||F_l(Pk, K)||_inf`` (AB13DD) if the loop is stable, else None: an achievable level for the K-step."""
    stable, _ = closed_loop_stability(Pk, K, nmeas, ncon)
    if not stable:
        return None
    try:
        return float(hinf_norm(closed_loop(Pk, K, nmeas, ncon))[0])
    except ValueError:
        return None


# ----------------------------------------------------------------------------- the iteration
def dk_iteration(P, blocks: BlockStructure, nmeas: int, ncon: int, options: DKOptions | None = None, *,
                 omega=None) -> DKIterationResult:
    """mu-synthesis by D-K iteration (thesis 3.6.1, steps 1-7).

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
    options : DKOptions, optional
        D orders, iteration count and stopping rule, D-data clip, K-step method
        and time limit, fit / mu options.
    omega : array_like, optional
        Frequency grid of the mu analysis and the D fit (default
        :func:`default_frequency_grid`, 60 points).

    Returns
    -------
    DKIterationResult
        The best iterate (smallest peak mu upper bound) and the whole history;
        ``result.log()`` is the per-iteration log (gamma, mu peak, K-step method, time).

    Raises
    ------
    ConfigError
        Inconsistent dimensions or options.
    SynthesisError
        The first (unscaled) K-step failed.  A failure in a later K-step ends
        the iteration (recorded in ``termination``) and the best iterate is returned.
    VerificationError
        The first controller does not stabilize the plant.
    """
    opt = options or DKOptions()
    t_start = time.perf_counter()
    P = control.ss(P)
    if not isinstance(blocks, BlockStructure):
        raise ConfigError("dk_iteration: blocks must be a BlockStructure")
    pp = partition_plant(P, nmeas, ncon)
    if pp["m1"] != blocks.n_w or pp["p1"] != blocks.n_z:
        raise ConfigError(f"dk_iteration: P has {pp['m1']} perturbation inputs and {pp['p1']} perturbation "
                          f"outputs, but {blocks!r} needs {blocks.n_w} and {blocks.n_z}")
    dk_blocks = _dk_structure(blocks)
    orders = _orders_per_block(opt.d_order, len(dk_blocks) - 1)
    omega = default_frequency_grid(P) if omega is None else np.atleast_1d(np.asarray(omega, float))
    if np.any(omega <= 0):
        raise ConfigError("dk_iteration: omega must be positive (the D fit is done on a log scale)")
    kstep = _kstep_callable(opt)

    history: list[DKIterationRecord] = []
    dfits: list = [None] * len(dk_blocks)
    Pk = P
    best = None
    hint = None
    termination = f"max_iter = {opt.max_iter} reached"
    for it in range(1, int(opt.max_iter) + 1):
        t0 = time.perf_counter()
        # K-step (steps 2 and 6): H-infinity synthesis on the D-scaled plant
        try:
            res = kstep(Pk, nmeas, ncon, gamma_hint=hint, time_limit=opt.kstep_time_limit)
        except (SynthesisError, VerificationError) as exc:
            if it == 1:
                raise
            termination = (f"K-step of iteration {it} failed after {time.perf_counter() - t0:.1f} s: "
                           f"{type(exc).__name__}: {exc}")
            break
        t_k = time.perf_counter() - t0
        K = balance_realization(res.controller) if res.controller.nstates else res.controller
        stable, alpha = closed_loop_stability(P, K, nmeas, ncon)
        if not stable:
            msg = (f"dk_iteration: the controller of iteration {it} does not stabilize the unscaled plant "
                   f"(spectral abscissa {alpha:.3g} of the balanced closed loop) although the scaled loop was "
                   "verified; the D-scale realization is probably ill-conditioned -- try a lower d_order or a "
                   "narrower dscale_range.")
            if it == 1:
                raise VerificationError(msg)
            termination = msg
            break
        N = closed_loop(P, K, nmeas, ncon)
        # mu analysis (step 3)
        mu = (opt.dstep.analysis(N, omega) if opt.dstep is not None
              else mu_frequency_response(N, omega, dk_blocks, **opt.mu_options))
        rec = DKIterationRecord(
            iteration=it, gamma=float(res.gamma), mu_peak_upper=mu.peak_upper, mu_peak_lower=mu.peak_lower,
            mu_peak_frequency=mu.peak_frequency, controller=K, controller_order=int(K.nstates),
            plant_order=int(Pk.nstates), d_orders=[0 if f is None else f.order for f in dfits],
            d_fits=list(dfits), mu=mu, time=0.0,
            hinf_info=dict(gamma_lmi=float(res.gamma_lmi), verified_norm=float(res.verified_norm),
                           gamma_hint=hint, time_total=res.info.get("time_total", t_k),
                           n_trials=res.info.get("n_trials"),
                           n_numerical_failures=res.info.get("n_numerical_failures"),
                           time_limit_hit=res.info.get("time_limit_hit")),
            kstep_method=str(res.info.get("method", getattr(opt.kstep, "__name__", "custom"))), kstep_time=t_k)
        history.append(rec)
        improved = best is None or rec.mu_peak_upper < best[0].mu_peak_upper * (1 - (opt.rtol or 0.0))
        if best is None or rec.mu_peak_upper < best[0].mu_peak_upper:
            best = (rec, Pk)
        if opt.stop_below is not None and rec.mu_peak_upper < opt.stop_below:
            termination = f"peak mu upper bound {rec.mu_peak_upper:.4g} < stop_below = {opt.stop_below:g}"
            rec.time = time.perf_counter() - t0
            break
        if opt.rtol is not None and not improved:
            termination = (f"peak mu upper bound did not improve by rtol = {opt.rtol:g} at iteration {it} "
                           f"({rec.mu_peak_upper:.4g} vs best {best[0].mu_peak_upper:.4g})")
            rec.time = time.perf_counter() - t0
            break
        if it == opt.max_iter:
            rec.time = time.perf_counter() - t0
            break
        if opt.dstep is not None:        # a replacement D-step (DKOptions.dstep)
            Pk, dfits = opt.dstep.scaled_plant(P, mu, omega, nmeas, ncon)
            hint = _scaled_norm(Pk, K, nmeas, ncon)
            rec.time = time.perf_counter() - t0
            continue
        # D-step (steps 4 and 5): fit |d_i(j w)| (last block normalized to 1) and scale the plant
        dmag = mu.dscale_magnitudes()
        if opt.dscale_range is not None:
            dmag = np.clip(dmag, *opt.dscale_range)
        weight = (mu.upper / mu.peak_upper) ** opt.fit_weight_power if opt.fit_weight == "mu" and mu.peak_upper > 0 \
            else np.ones_like(omega)
        weight = np.where(weight > 0, weight, 0.0)
        if not np.any(weight > 0):
            weight = np.ones_like(omega)
        dfits = [fit_dscale(omega, dmag[:, i], orders[i], weight=weight, options=opt.fit)
                 for i in range(len(dk_blocks) - 1)]
        dfits.append(None)
        Pk = scale_plant(P, dk_blocks, dfits, nmeas, ncon)
        # the current controller on the new scaled plant: an achievable level (bracket of the next K-step)
        hint = _scaled_norm(Pk, K, nmeas, ncon)
        rec.time = time.perf_counter() - t0

    brec, bplant = best
    mu_final = brec.mu
    if opt.final_analysis and dk_blocks is not blocks and opt.dstep is None:
        mu_final = mu_frequency_response(closed_loop(P, brec.controller, nmeas, ncon), omega, blocks,
                                         **opt.mu_options)
    return DKIterationResult(controller=brec.controller, best_iteration=brec.iteration,
                             mu_peak=brec.mu_peak_upper, history=history, mu=mu_final,
                             closed_loop=closed_loop(P, brec.controller, nmeas, ncon),
                             scaled_plant=bplant, omega=omega, termination=termination,
                             info=dict(dk_blocks=dk_blocks, d_orders=orders, options=opt,
                                       time_total=time.perf_counter() - t_start))
