"""Closed-loop simulation of a nonlinear plant with an LTI or a scheduled controller.

The closed loop simulated by :func:`simulate_closed_loop` is::

    plant           x'  = f(t, x, v)              v = plant_input(t, u)   (default v = u)
    plant output    y   = h(t, x)                 (must not depend on u)
    controller in   e   = g(t, y)                 (e.g. e = r(t) - y)
    controller      xk' = A_k(rho) xk + B_k(rho) e
                    u   = C_k(rho) xk + D_k(rho) e

where the controller matrices are provided by a controller object,
``controller.matrices(t, x, y) -> (A_k, B_k, C_k, D_k)``:

* :class:`LTIController` wraps a ``control.StateSpace`` (or transfer function,
  static gain, or ``(A, B, C, D)`` tuple) and returns constant matrices;
* :class:`ScheduledController` evaluates a user callable
  ``matrices(rho) -> (A_k, B_k, C_k, D_k)`` at the current scheduling value
  ``rho = scheduling(t, x, y)`` -- e.g. ``rho = p(x)`` for the quasi-LPV
  manipulator and RTAC controllers, ``rho = (Z_alpha(t), M_alpha(t))`` for the
  missile.  The LFT gain-scheduling helper supplies ``F_l(K, Theta(rho))``
  through this callable.

Because ``y`` does not depend on ``u`` the loop has no algebraic loop: for a
given combined state ``z = [x, xk]`` the signals ``y, e, u`` and the combined
derivative ``z' = F(t, z)`` are explicit.  The sign of the feedback is fixed by
``g`` (``e = r - y`` gives the usual negative feedback ``u = K (r - y)``; note
that :mod:`lmicontrol.analysis.verify` uses the positive-feedback convention
``u = K y`` of ``hinfsyn``, i.e. ``g(t, y) = y`` there).  Disturbances and
exogenous time-varying parameters are closed over in ``f`` or enter through
``plant_input`` (e.g. the RTAC plant input ``[F, N] = [d(t), u]``).

Two integrators sit behind the same interface:

``method="trapezoidal"``
    The fixed-step trapezoidal rule of thesis section 2.5, (2.5.1)-(2.5.3),
    applied to the combined plant + controller state, with the implicit
    equation solved by the thesis's fixed-point iteration to a convergence
    limit (default ``1e-8``) or, optionally, by a (modified) Newton iteration.
    This integrator is hand-written (scipy has no fixed-step implicit
    trapezoidal integrator with a prescribed convergence limit).
``method="scipy"``
    :func:`scipy.integrate.solve_ivp` with an adaptive stiff method
    (``"Radau"`` by default, or ``"BDF"``/``"LSODA"``), sampled at the same
    output times through its dense output.

Arrays in :class:`SimulationResult` follow the python-control convention of
:func:`control.forced_response`: signals are shaped ``(n_signals, n_times)``.

Public API::

    LTIController(sys)
    ScheduledController(matrices, scheduling, name=None, cache=True)
    tracking_error(reference) -> g(t, y)
    simulate_closed_loop(plant, controller, x0, t_final, *, output=None,
                         controller_input=None, plant_input=None, xk0=None,
                         method="trapezoidal", dt=1e-3, output_times=None,
                         tol=1e-8, max_iter=50, iteration="fixed-point",
                         initial_guess="euler", jacobian=None,
                         scipy_method="Radau", rtol=1e-8, atol=1e-10,
                         max_step=inf, record=None, admissible=None,
                         raise_on_violation=False) -> SimulationResult
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np
import control
import scipy.integrate
import scipy.interpolate
import scipy.linalg

from .errors import ConfigError, SimulationError
from .trajectories import repeat_last

__all__ = [
    "LTIController",
    "ScheduledController",
    "SimulationResult",
    "SimulationStats",
    "simulate_closed_loop",
    "tracking_error",
]


# ---------------------------------------------------------------------------
# Controllers
# ---------------------------------------------------------------------------
def _as_matrices(A, B, C, D, where: str):
    """Convert controller matrices to 2-D float arrays and check their sizes."""
    D = np.atleast_2d(np.asarray(D, dtype=float))
    n_out, n_in = D.shape
    A = np.asarray(A, dtype=float)
    n = 0 if A.size == 0 else A.shape[0]
    A = A.reshape(n, n)
    B = np.asarray(B, dtype=float).reshape(n, n_in)
    C = np.asarray(C, dtype=float).reshape(n_out, n)
    if not all(np.all(np.isfinite(M)) for M in (A, B, C, D)):
        raise SimulationError(f"{where}: controller matrices contain NaN or Inf")
    return A, B, C, D


class LTIController:
    """Linear time-invariant controller ``xk' = A xk + B e``, ``u = C xk + D e``.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction, array_like or tuple
        The controller.  A transfer function is converted with
        :func:`control.ss`; a 2-D array is a static gain ``u = D e`` (no
        states); a tuple is ``(A, B, C, D)``.

    Attributes
    ----------
    A, B, C, D : ndarray
        The (constant) controller matrices.
    nstates, ninputs, noutputs : int
        Number of controller states, inputs (size of ``e``) and outputs
        (size of ``u``).
    """

    is_constant = True

    def __init__(self, sys):
        if isinstance(sys, tuple) and len(sys) == 4:
            A, B, C, D = sys
        elif isinstance(sys, control.LTI):
            ss = control.ss(sys)
            A, B, C, D = ss.A, ss.B, ss.C, ss.D
            if not ss.isctime():
                raise ConfigError("LTIController needs a continuous-time system (dt = 0); "
                                  f"got dt = {ss.dt!r}")
        else:
            D = np.atleast_2d(np.asarray(sys, dtype=float))
            A = np.zeros((0, 0))
            B = np.zeros((0, D.shape[1]))
            C = np.zeros((D.shape[0], 0))
        self.A, self.B, self.C, self.D = _as_matrices(A, B, C, D, "LTIController")
        self.nstates = self.A.shape[0]
        self.noutputs, self.ninputs = self.D.shape

    def matrices(self, t, x, y):
        """Return the constant ``(A, B, C, D)``; the arguments are ignored."""
        return self.A, self.B, self.C, self.D

    def __repr__(self):
        return (f"LTIController(nstates={self.nstates}, ninputs={self.ninputs}, "
                f"noutputs={self.noutputs})")


class ScheduledController:
    """Parameter-scheduled controller ``K(rho)`` with ``rho = scheduling(t, x, y)``.

    Parameters
    ----------
    matrices : callable
        ``matrices(rho) -> (A_k, B_k, C_k, D_k)``, the controller realization at
        the scheduling value ``rho`` (e.g. ``F_l(K, Theta(rho))`` from the LFT
        gain-scheduling helper, or a polytopic interpolation of vertex
        controllers).  The state dimension must not depend on ``rho``.
    scheduling : callable
        ``scheduling(t, x, y) -> rho``, computed from time, plant state and
        plant output -- e.g. ``lambda t, x, y: plant.scheduling_parameters(x)``
        for a quasi-LPV plant, or ``lambda t, x, y: (Z(t), M(t))`` for an
        exogenously scheduled one.
    name : str, optional
        Used in error messages.
    cache : bool
        Keep the matrices of the last scheduling value and return them again
        while ``rho`` stays the same, bit for bit (default).  The integrator
        evaluates the loop several times at one ``t_{k+1}`` (the iterations of
        (2.5.3), the finite-difference Jacobian), and a ``rho`` that depends on
        ``t`` only, or on plant states that did not move, repeats.  Requires
        ``matrices`` to be a pure function of ``rho`` and the caller not to
        modify the returned arrays; ``False`` evaluates ``matrices`` at every call.

    Notes
    -----
    The sizes are established by evaluating ``matrices`` once at the initial
    condition (:func:`simulate_closed_loop` does this); they are not
    re-checked at every step, for speed.
    """

    is_constant = False

    def __init__(self, matrices: Callable, scheduling: Callable, name: Optional[str] = None,
                 cache: bool = True):
        if not callable(matrices) or not callable(scheduling):
            raise ConfigError("ScheduledController needs callables matrices(rho) and "
                              "scheduling(t, x, y)")
        self.scheduling = scheduling
        self.name = name or "ScheduledController"
        self.cache = bool(cache)
        self.nstates = self.ninputs = self.noutputs = None
        self._evaluate = repeat_last(matrices) if self.cache else matrices

    def matrices(self, t, x, y):
        """Return ``(A_k, B_k, C_k, D_k)`` at ``rho = scheduling(t, x, y)``.

        With ``cache``, a ``rho`` whose float64 representation equals the last
        one byte for byte (so ``-0.0`` and ``0.0`` differ, as they may for
        ``matrices``) returns the last matrices without calling ``matrices``
        (:func:`lmicontrol.trajectories.repeat_last`).
        """
        return self._evaluate(self.scheduling(t, x, y))

    def _establish_sizes(self, t, x, y):
        A, B, C, D = _as_matrices(*self.matrices(t, x, y), where=self.name)
        self.nstates = A.shape[0]
        self.noutputs, self.ninputs = D.shape

    def __repr__(self):
        return f"{self.name}(nstates={self.nstates}, ninputs={self.ninputs}, noutputs={self.noutputs})"


def tracking_error(reference) -> Callable:
    """Controller-input map ``g(t, y) = r(t) - y`` for error feedback ``u = K (r - y)``.

    Parameters
    ----------
    reference : callable or array_like
        ``r(t)`` (callable returning an array the size of ``y``) or a constant
        reference (a step applied at ``t = 0``).

    Returns
    -------
    callable
        ``g(t, y)``.
    """
    if callable(reference):
        return lambda t, y: np.asarray(reference(t), dtype=float) - y
    r = np.asarray(reference, dtype=float)
    return lambda t, y: r - y


# ---------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------
@dataclass
class SimulationStats:
    """Integrator statistics.

    Attributes
    ----------
    method : str
        ``"trapezoidal/fixed-point"``, ``"trapezoidal/newton"`` or
        ``"scipy/<solver>"``.
    n_steps : int
        Number of integration steps taken.
    dt : float or None
        Fixed step of the trapezoidal rule (``t_final / n_steps``); ``None``
        for the adaptive solver.
    n_fev : int
        Evaluations of the combined closed-loop vector field (including those
        spent on finite-difference Jacobians).
    n_jev : int
        Jacobian evaluations (finite-difference or user supplied).
    n_lu : int
        LU decompositions.
    max_iterations, mean_iterations : int, float
        Largest and mean number of fixed-point/Newton iterations per step
        (0 for the adaptive solver).
    wall_time : float
        Seconds spent integrating (without the output post-processing).
    message : str
        Solver message.
    """

    method: str
    n_steps: int
    dt: Optional[float]
    n_fev: int
    n_jev: int = 0
    n_lu: int = 0
    max_iterations: int = 0
    mean_iterations: float = 0.0
    wall_time: float = 0.0
    message: str = ""


@dataclass
class SimulationResult:
    """Closed-loop trajectory at the output times.

    All signals are shaped ``(n_signals, n_times)`` (python-control convention).

    Attributes
    ----------
    t : ndarray, shape (n_times,)
        Output times.
    x : ndarray
        Plant state.
    xk : ndarray
        Controller state (``(0, n_times)`` for a static controller).
    u : ndarray
        Controller output.
    plant_input : ndarray
        Input actually applied to the plant, ``plant_input(t, u)`` (equals
        ``u`` when no input map is given).
    y : ndarray
        Plant output ``h(t, x)``.
    e : ndarray
        Controller input ``g(t, y)``.
    recorded : ndarray or None
        ``record(t, x, y)`` at the output times (e.g. the scheduling
        parameters ``p(t)``), if requested.
    admissible : ndarray of bool or None
        ``admissible(t, x, y)`` at the output times, if requested.
    stats : SimulationStats
        Integrator statistics.
    """

    t: np.ndarray
    x: np.ndarray
    xk: np.ndarray
    u: np.ndarray
    plant_input: np.ndarray
    y: np.ndarray
    e: np.ndarray
    recorded: Optional[np.ndarray]
    admissible: Optional[np.ndarray]
    stats: SimulationStats = field(repr=False)

    @property
    def violation_times(self) -> np.ndarray:
        """Output times at which the admissibility check failed (empty if none or unchecked)."""
        if self.admissible is None:
            return np.zeros(0)
        return self.t[~self.admissible]

    @property
    def first_violation(self) -> Optional[float]:
        """First output time at which the admissibility check failed, or ``None``."""
        v = self.violation_times
        return float(v[0]) if v.size else None


# ---------------------------------------------------------------------------
# Closed-loop vector field
# ---------------------------------------------------------------------------
class _LastEvaluation:
    """The combined state ``z`` of the latest closed-loop evaluation and the controller's ``(C_k, D_k)`` in it."""

    __slots__ = ("z", "output_matrices")

    def __init__(self):
        self.z = self.output_matrices = None


def _closed_loop_vector_field(plant, output, controller_input, plant_input, controller, n_x):
    """Build ``F(t, z)`` for the combined state ``z = [x, xk]``, and the record of its last evaluation.

    For an :class:`LTIController` the constant matrices are bound once so that
    the per-evaluation cost is a handful of small matrix-vector products.
    Returns ``(F, last)``, ``last`` a :class:`_LastEvaluation` that ``F`` of a
    scheduled controller overwrites at every call.
    """
    identity_input = plant_input is None
    last = _LastEvaluation()
    if controller.is_constant:
        A, B, C, D = controller.matrices(0.0, None, None)
        n_u = D.shape[0]
        static = A.shape[0] == 0
        # one stacked product [u; xk_dot] = [[C, D], [A, B]] [xk; e] per evaluation
        CD_AB = np.block([[C, D], [A, B]])

        def F(t, z):
            x = z[:n_x]
            y = output(t, x)
            e = controller_input(t, y)
            if static:
                v = D @ e if identity_input else plant_input(t, D @ e)
                return np.asarray(plant(t, x, v), dtype=float)
            w = CD_AB @ np.concatenate((z[n_x:], e))
            v = w[:n_u] if identity_input else plant_input(t, w[:n_u])
            return np.concatenate((plant(t, x, v), w[n_u:]))
    else:
        def F(t, z):
            x = z[:n_x]
            xk = z[n_x:]
            y = output(t, x)
            e = controller_input(t, y)
            A, B, C, D = controller.matrices(t, x, y)
            last.z, last.output_matrices = z, (C, D)
            u = C @ xk + D @ e
            v = u if identity_input else plant_input(t, u)
            return np.concatenate((plant(t, x, v), A @ xk + B @ e))
    return F, last


class _GridMatrices:
    """The scheduled controller's output matrices ``(C_k, D_k)`` at the trapezoidal grid points, as evaluated.

    :meth:`store` is called with each accepted ``(t_k, z_k)``.  The trapezoidal
    rule's last evaluation of a step is at the accepted state, so the matrices
    are those of ``last``, and :func:`_assemble_result` need not evaluate the
    controller again at the output times (a state that was not the last
    evaluated one is evaluated once more).  ``A_k, B_k`` are not kept.
    """

    def __init__(self, F, last, n_t):
        self._F, self._last = F, last
        self.output_matrices = [None] * n_t

    def store(self, k, t, z):
        if self._last.z is not z:
            self._F(t, z)
        self.output_matrices[k] = self._last.output_matrices


def _finite_difference_jacobian(F, t, z, fz):
    """Forward-difference Jacobian ``dF/dz`` (hand-written; ``n_z`` evaluations of ``F``).

    The step ``h_j = sqrt(eps) * max(1, |z_j|)`` is the usual choice balancing
    truncation and round-off error.
    """
    n = z.size
    J = np.empty((n, n))
    h = np.sqrt(np.finfo(float).eps) * np.maximum(1.0, np.abs(z))
    for j in range(n):
        zj = z.copy()
        zj[j] += h[j]
        J[:, j] = (F(t, zj) - fz) / h[j]
    return J


# ---------------------------------------------------------------------------
# Trapezoidal rule of section 2.5 (hand-written)
# ---------------------------------------------------------------------------
def _trapezoidal(F, z0, t_grid, *, tol, max_iter, iteration, initial_guess, jacobian, observe=None):
    """Integrate ``z' = F(t, z)`` on ``t_grid`` with the trapezoidal rule (2.5.1).

    Returns the states and derivatives at every grid point and the statistics.
    ``observe(k, t_k, z_k)``, if given, is called with every accepted state
    right after the last evaluation of ``F`` at it.
    """
    n_steps = t_grid.size - 1
    T = float(t_grid[1] - t_grid[0])
    half_T = 0.5 * T
    n_z = z0.size
    Z = np.empty((n_steps + 1, n_z))
    Z_dot = np.empty((n_steps + 1, n_z))
    z = z0.copy()
    f = np.asarray(F(t_grid[0], z), dtype=float)
    if f.shape != z.shape:
        raise SimulationError(f"closed-loop derivative has shape {f.shape}, expected {z.shape}: "
                              "check that plant(t, x, u) returns one derivative per plant state")
    Z[0], Z_dot[0] = z, f
    if observe is not None:
        observe(0, t_grid[0], z)
    n_fev, n_jev, n_lu = 1, 0, 0
    max_used, total_used = 0, 0
    use_euler = initial_guess == "euler"
    newton = iteration == "newton"
    lu = None                      # LU of I - T/2 J (modified Newton, refreshed on demand)
    eye = np.eye(n_z)

    for k in range(n_steps):
        t1 = t_grid[k + 1]
        base = z + half_T * f                      # x_k + T/2 x_dot_k of (2.5.1)
        # initial guess of x_{k+1}: the thesis assumes x_{k+1} = x_k (section 2.5);
        # the explicit Euler predictor converges to the same x_{k+1} in one iteration fewer
        z_new = z + T * f if use_euler else z.copy()
        f_new = F(t1, z_new)
        n_fev += 1
        if not newton:
            # fixed-point iteration x_{k+1} <- x_k + T/2 (x_dot_k + F(x_{k+1}))  (2.5.3)
            previous_delta, ratio = np.nan, np.nan
            for i in range(1, max_iter + 1):
                z_next = base + half_T * f_new
                delta = float(np.abs(z_next - z_new).max())
                z_new = z_next
                f_new = F(t1, z_new)
                n_fev += 1
                if delta <= tol:
                    break
                if not np.isfinite(delta):
                    break
                if previous_delta > 0:
                    ratio = delta / previous_delta     # ~ T L / 2, the contraction factor
                previous_delta = delta
            if not (delta <= tol):
                _raise_no_convergence(t_grid[k], T, tol, max_iter, delta, ratio,
                                      float(np.max(np.abs(z))))
        else:
            # modified Newton on G(z) = z - x_k - T/2 (x_dot_k + F(t_{k+1}, z)) = 0
            for attempt in range(2):
                if lu is None:
                    J = (jacobian(t1, z_new) if jacobian is not None
                         else _finite_difference_jacobian(F, t1, z_new, f_new))
                    n_jev += 1
                    if jacobian is None:
                        n_fev += n_z
                    J = np.asarray(J, dtype=float)
                    if not np.all(np.isfinite(J)):
                        raise SimulationError(
                            f"trapezoidal rule: the Jacobian of the closed loop is not finite at "
                            f"t = {t_grid[k]:.6g} s (dt = {T:.3g} s, max |z| = "
                            f"{np.max(np.abs(z_new)):.3g}); the state is escaping to infinity")
                    lu, piv = scipy.linalg.lu_factor(eye - half_T * J, check_finite=False)
                    # the LAPACK solve of scipy.linalg.lu_solve, without its per-call checks
                    getrs, = scipy.linalg.get_lapack_funcs(("getrs",), (lu,))
                    n_lu += 1
                    fresh = True
                else:
                    fresh = False
                z_try, f_try = z_new, f_new
                delta = np.inf
                # a stale Jacobian gets a few iterations before it is refreshed
                for i in range(1, (max_iter if fresh else min(max_iter, 5)) + 1):
                    residual = z_try - base - half_T * f_try
                    dz, info = getrs(lu, piv, -residual)
                    if info != 0:
                        raise SimulationError(f"trapezoidal rule: LAPACK getrs failed (info = {info}) at "
                                              f"t = {t_grid[k]:.6g} s")
                    z_try = z_try + dz
                    f_try = F(t1, z_try)
                    n_fev += 1
                    delta = float(np.abs(dz).max())
                    if delta <= tol or not np.isfinite(delta):
                        break
                if delta <= tol:
                    z_new, f_new = z_try, f_try
                    if i > 3:                       # slow convergence: refresh J next step
                        lu = None
                    break
                lu = None                           # stale Jacobian: retry with a fresh one
                if fresh:
                    break
            if not (delta <= tol):
                raise SimulationError(
                    f"trapezoidal rule: Newton iteration did not converge at t = {t_grid[k]:.6g} s "
                    f"(step dt = {T:.3g} s) within max_iter = {max_iter} iterations: last "
                    f"correction {delta:.3g} > tol = {tol:.3g}.  The closed loop may have left its "
                    "domain of definition or escaped to infinity; try a smaller dt or check the "
                    "controller/plant.")
        if not np.isfinite(z_new).all():
            raise SimulationError(f"trapezoidal rule: state became non-finite at t = {t1:.6g} s "
                                  f"(dt = {T:.3g} s); the closed loop is unstable or dt too large")
        max_used = max(max_used, i)
        total_used += i
        z, f = z_new, np.asarray(f_new, dtype=float)   # x_{k+1} is stored and becomes x_k
        Z[k + 1], Z_dot[k + 1] = z, f
        if observe is not None:
            observe(k + 1, t1, z)

    stats = dict(n_steps=n_steps, dt=T, n_fev=n_fev, n_jev=n_jev, n_lu=n_lu,
                 max_iterations=max_used, mean_iterations=total_used / max(n_steps, 1))
    return Z, Z_dot, stats


def _raise_no_convergence(t, T, tol, max_iter, delta, ratio, state_size):
    """Raise the :class:`SimulationError` of a non-converging fixed-point iteration."""
    if np.isfinite(ratio) and ratio > 0:
        # the corrections shrink like (T L / 2)^i: ratio ~ T L / 2, hence L ~ 2 ratio / T;
        # the suggested dt = 1 / L gives a contraction ratio of about 1/2
        lipschitz = 2.0 * ratio / T
        hint = (f"The last corrections shrank by a factor {ratio:.3g} per iteration (must be well "
                f"below 1), i.e. an effective Lipschitz constant L ~ {lipschitz:.3g} 1/s at "
                f"max |[x, xk]| = {state_size:.3g}; fixed-point iteration converges only if "
                f"dt*L/2 < 1, so use dt below about {1.0 / lipschitz:.3g} s")
    else:
        hint = ("Fixed-point iteration converges only if dt*L/2 < 1 (L: Lipschitz constant of "
                "the closed-loop vector field, about the magnitude of its fastest eigenvalue); "
                "use a smaller dt")
    raise SimulationError(
        f"trapezoidal rule: fixed-point iteration did not converge at t = {t:.6g} s "
        f"(step dt = {T:.3g} s) within max_iter = {max_iter} iterations: last correction "
        f"{delta:.3g} > tol = {tol:.3g}.  {hint}, or pass iteration='newton' "
        "(converges for stiff loops, e.g. fast controller poles), or method='scipy'.")


# ---------------------------------------------------------------------------
# Driver
# ---------------------------------------------------------------------------
def _as_callable_or_identity(fn, name):
    if fn is None:
        return lambda t, y: y
    if not callable(fn):
        raise ConfigError(f"{name} must be callable or None, got {type(fn).__name__}")
    return lambda t, y: np.asarray(fn(t, y), dtype=float)


def simulate_closed_loop(plant: Callable, controller, x0, t_final: float, *,
                         output: Optional[Callable] = None,
                         controller_input: Optional[Callable] = None,
                         plant_input: Optional[Callable] = None,
                         xk0=None,
                         method: str = "trapezoidal",
                         dt: float = 1e-3,
                         output_times=None,
                         tol: float = 1e-8,
                         max_iter: int = 50,
                         iteration: str = "fixed-point",
                         initial_guess: str = "euler",
                         jacobian: Optional[Callable] = None,
                         scipy_method: str = "Radau",
                         rtol: float = 1e-8,
                         atol: float = 1e-10,
                         max_step: float = np.inf,
                         record: Optional[Callable] = None,
                         admissible: Optional[Callable] = None,
                         raise_on_violation: bool = False) -> SimulationResult:
    """Simulate a nonlinear plant in closed loop with an LTI or scheduled controller.

    Parameters
    ----------
    plant : callable
        ``plant(t, x, v) -> x_dot``, the nonlinear plant (e.g.
        ``lambda t, x, v: TwoLinkManipulator().vector_field(x, v)``).
        Disturbances and exogenous parameters may be closed over.
    controller : LTIController, ScheduledController or control.StateSpace
        Any object with ``matrices(t, x, y) -> (A_k, B_k, C_k, D_k)``,
        ``is_constant`` and sizes; a python-control system is wrapped in
        :class:`LTIController`.
    x0 : array_like
        Initial plant state.
    t_final : float
        Final time; the simulation runs on ``[0, t_final]``.
    output : callable, optional
        Plant output ``h(t, x) -> y``.  It must not depend on the control
        input (no direct feedthrough), so that the loop has no algebraic loop.
        Default ``y = x``.
    controller_input : callable, optional
        ``g(t, y) -> e``, the controller input (e.g. :func:`tracking_error`,
        or ``lambda t, y: [r(t) - y[0], y[1]]`` for the missile).  Default
        ``e = y``.
    plant_input : callable, optional
        ``plant_input(t, u) -> v``, the input applied to the plant (e.g.
        ``lambda t, u: [d(t), u[0]]`` for the RTAC).  Default ``v = u``.
    xk0 : array_like, optional
        Initial controller state, default zero.
    method : {"trapezoidal", "scipy"}
        Integrator, see Notes.
    dt : float
        Trapezoidal step size ``T``.  The interval is split evenly into
        ``ceil(t_final / dt)`` steps (section 2.5), so the step actually used
        (reported in ``stats.dt``) is at most ``dt``.  For ``method="scipy"``
        it only sets the default output grid.
    output_times : array_like, optional
        Times in ``[0, t_final]`` at which the result is reported.  Default:
        the trapezoidal grid ``0, T, 2T, ..., t_final``.  Between grid points
        the trapezoidal solution is interpolated by the cubic Hermite spline
        through the stored states and derivatives
        (:class:`scipy.interpolate.CubicHermiteSpline`); the scipy solution
        uses :func:`~scipy.integrate.solve_ivp`'s dense output (``t_eval``).
    tol : float
        Convergence limit of the trapezoidal iteration, default ``1e-8`` as in
        section 2.5: iteration stops when the largest absolute change of any
        state component between successive iterates is ``<= tol``.  (The
        criterion is absolute, as in the thesis; scale the states if they are
        far from order one.)
    max_iter : int
        Maximum number of iterations per trapezoidal step.
    iteration : {"fixed-point", "newton"}
        ``"fixed-point"`` is the thesis's iteration (2.5.3); it is a
        contraction only if ``T L / 2 < 1`` with ``L`` the Lipschitz constant
        of the closed-loop vector field, so stiff loops (fast controller
        poles, high gains) need a small step.  ``"newton"`` solves the same
        implicit equation (2.5.1) by a modified Newton iteration with the
        Jacobian ``I - T/2 dF/dz`` factored once and reused until convergence
        slows down; ``dF/dz`` is computed by forward differences (hand-written)
        unless ``jacobian`` is given.  Both converge to the same ``x_{k+1}``
        (to within ``tol``).
    initial_guess : {"euler", "previous"}
        Starting value of the iteration for ``x_{k+1}``: ``"previous"`` is
        the thesis's ``x_{k+1} = x_k``; ``"euler"`` (default) is the explicit
        Euler predictor ``x_k + T x_dot_k``, which converges to the same
        ``x_{k+1}`` but usually one iteration earlier.
    jacobian : callable, optional
        ``jacobian(t, z) -> dF/dz`` of the combined closed-loop vector field
        ``z = [x, xk]``; used by ``iteration="newton"`` and passed to
        ``solve_ivp`` as ``jac``.
    scipy_method : {"Radau", "BDF", "LSODA"}
        Adaptive stiff solver of :func:`scipy.integrate.solve_ivp`.
    rtol, atol : float
        Tolerances of the adaptive solver.
    max_step : float
        Largest step of the adaptive solver (e.g. the width of the shortest
        pulse in a reference or disturbance, which it could otherwise step
        over).
    record : callable, optional
        ``record(t, x, y) -> array``, an extra signal stored at the output
        times (e.g. the scheduling parameters ``p(x)``).
    admissible : callable, optional
        ``admissible(t, x, y) -> bool``, a condition that should hold along
        the trajectory (e.g. ``p`` inside the design box).  It is evaluated
        at the output times and the outcome is stored in
        ``result.admissible`` / ``result.violation_times``.
    raise_on_violation : bool
        Raise :class:`SimulationError` naming the first output time where
        ``admissible`` is false, instead of only reporting it.  The check is
        made after the integration, so an integration failure (e.g. the state
        escaping after leaving the admissible set) is raised first.

    Returns
    -------
    SimulationResult
        Trajectory at the output times and integrator statistics.

    Raises
    ------
    ConfigError
        Invalid option or inconsistent dimensions.
    SimulationError
        The trapezoidal iteration did not converge (the message names the
        time, the step and what to try), the state became non-finite, the
        adaptive solver failed, or (with ``raise_on_violation``) the
        admissibility condition failed.

    Notes
    -----
    The trapezoidal rule (2.5.1), ``x_{k+1} = x_k + T/2 (x_dot_k +
    x_dot_{k+1})``, is applied to the combined state ``z = [x, xk]`` with the
    evaluation of ``x_dot_{k+1} = F(t_{k+1}, x_{k+1})`` inside the iteration
    (2.5.3), so controller and plant are advanced together, as in the thesis.
    It is A-stable and second-order accurate; with the fixed-point iteration
    the step is limited by convergence of the iteration, not by stability.

    A jump of a reference, disturbance or exogenous parameter at ``t > 0``
    makes the trapezoidal step containing it first-order accurate (the
    global error becomes O(dt) instead of O(dt^2)), also when the jump falls
    on a grid point, since ``x_dot_{k+1}`` is evaluated with the post-jump
    value; steps at ``t = 0`` are harmless.  Split the simulation at the jump
    (restart from the final state) when second order matters.  For the
    adaptive solver limit ``max_step`` so that a short pulse is not stepped
    over.

    Examples
    --------
    Manipulator of chapter 5 with a PD controller per joint on the error
    ``r - q``:

    >>> import numpy as np, control
    >>> from lmicontrol.models import TwoLinkManipulator
    >>> arm = TwoLinkManipulator()
    >>> s = control.tf("s")
    >>> k = control.ss(50 + 20 * s / (0.02 * s + 1))
    >>> res = simulate_closed_loop(lambda t, x, u: arm.vector_field(x, u),
    ...                            control.append(k, k), x0=np.zeros(4), t_final=5.0,
    ...                            output=lambda t, x: x[:2],
    ...                            controller_input=tracking_error(np.deg2rad([30, 60])))
    >>> bool(np.allclose(res.y[:, -1], np.deg2rad([30, 60]), atol=1e-3))
    True
    """
    # -- options -------------------------------------------------------------
    if method not in ("trapezoidal", "scipy"):
        raise ConfigError(f"method = {method!r}: use 'trapezoidal' (thesis section 2.5) or 'scipy'")
    if iteration not in ("fixed-point", "newton"):
        raise ConfigError(f"iteration = {iteration!r}: use 'fixed-point' (2.5.3) or 'newton'")
    if initial_guess not in ("euler", "previous"):
        raise ConfigError(f"initial_guess = {initial_guess!r}: use 'euler' or 'previous'")
    t_final = float(t_final)
    if not (np.isfinite(t_final) and t_final > 0):
        raise ConfigError(f"t_final = {t_final!r} must be finite and > 0")
    if not (np.isfinite(dt) and dt > 0):
        raise ConfigError(f"dt = {dt!r} must be finite and > 0")
    if not (tol > 0):
        raise ConfigError(f"tol = {tol!r} must be > 0 (the thesis uses 1e-8)")
    if int(max_iter) < 1:
        raise ConfigError(f"max_iter = {max_iter!r} must be >= 1")
    max_iter = int(max_iter)
    if not callable(plant):
        raise ConfigError("plant must be a callable plant(t, x, u) -> x_dot")
    if isinstance(controller, control.LTI) or not hasattr(controller, "matrices"):
        controller = LTIController(controller)

    h = output if output is not None else (lambda t, x: x)
    g = _as_callable_or_identity(controller_input, "controller_input")
    if plant_input is not None and not callable(plant_input):
        raise ConfigError("plant_input must be callable plant_input(t, u) -> v, or None")
    output_fn = lambda t, x: np.asarray(h(t, x), dtype=float)  # noqa: E731

    # -- dimensions, checked once at t = 0 -------------------------------------
    x0 = np.asarray(x0, dtype=float).ravel()
    n_x = x0.size
    y0 = output_fn(0.0, x0)
    e0 = g(0.0, y0)
    if isinstance(controller, ScheduledController):
        controller._establish_sizes(0.0, x0, y0)
    else:
        _as_matrices(*controller.matrices(0.0, x0, y0), where=type(controller).__name__)
    n_k = controller.nstates
    if e0.ndim != 1 or e0.size != controller.ninputs:
        raise ConfigError(f"controller input e = g(0, y) has shape {e0.shape} but the controller "
                          f"has {controller.ninputs} inputs; check output/controller_input")
    xk0 = np.zeros(n_k) if xk0 is None else np.asarray(xk0, dtype=float).ravel()
    if xk0.size != n_k:
        raise ConfigError(f"xk0 has {xk0.size} entries, the controller has {n_k} states")
    z0 = np.concatenate((x0, xk0))

    F, last = _closed_loop_vector_field(plant, output_fn, g, plant_input, controller, n_x)

    # -- time grid -----------------------------------------------------------
    n_steps = max(int(np.ceil(t_final / dt - 1e-9)), 1)
    t_grid = np.linspace(0.0, t_final, n_steps + 1)   # T = t_final / n_steps  (section 2.5)
    if output_times is None:
        t_out = t_grid
    else:
        t_out = np.asarray(output_times, dtype=float).ravel()
        if t_out.size == 0 or np.any(np.diff(t_out) < 0):
            raise ConfigError("output_times must be a non-empty, non-decreasing sequence")
        if t_out[0] < 0 or t_out[-1] > t_final * (1 + 1e-12):
            raise ConfigError(f"output_times must lie in [0, t_final = {t_final}]; got "
                              f"[{t_out[0]}, {t_out[-1]}]")
        t_out = np.clip(t_out, 0.0, t_final)

    # -- integrate ----------------------------------------------------------
    start = _time.perf_counter()
    grid_matrices = None
    if method == "trapezoidal":
        if output_times is None and not controller.is_constant:
            grid_matrices = _GridMatrices(F, last, t_grid.size)   # outputs on the grid: keep C_k, D_k
        Z, Z_dot, st = _trapezoidal(F, z0, t_grid, tol=tol, max_iter=max_iter, iteration=iteration,
                                    initial_guess=initial_guess, jacobian=jacobian,
                                    observe=None if grid_matrices is None else grid_matrices.store)
        wall = _time.perf_counter() - start
        if output_times is None:
            Z_out = Z.T
        else:
            spline = scipy.interpolate.CubicHermiteSpline(t_grid, Z, Z_dot, axis=0)
            Z_out = spline(t_out).T
        stats = SimulationStats(method=f"trapezoidal/{iteration}", wall_time=wall,
                                message="converged at every step", **st)
    else:
        if scipy_method not in ("Radau", "BDF", "LSODA"):
            raise ConfigError(f"scipy_method = {scipy_method!r}: use a stiff solver, "
                              "'Radau', 'BDF' or 'LSODA'")
        kwargs = {} if jacobian is None else {"jac": jacobian}
        sol = scipy.integrate.solve_ivp(F, (0.0, t_final), z0, method=scipy_method,
                                        dense_output=True, rtol=rtol, atol=atol,
                                        max_step=max_step, **kwargs)
        wall = _time.perf_counter() - start
        if not sol.success:
            raise SimulationError(f"solve_ivp ({scipy_method}) failed at t = {sol.t[-1]:.6g} s: "
                                  f"{sol.message}; the closed loop may be unstable or leave the "
                                  "domain of the plant model")
        Z_out = np.atleast_2d(sol.sol(t_out)).reshape(z0.size, t_out.size)   # dense output
        stats = SimulationStats(method=f"scipy/{scipy_method}", n_steps=int(sol.t.size - 1),
                                dt=None, n_fev=int(sol.nfev), n_jev=int(sol.njev),
                                n_lu=int(sol.nlu), wall_time=wall, message=str(sol.message))

    return _assemble_result(t_out, Z_out, n_x, controller, output_fn, g, plant_input,
                            record, admissible, raise_on_violation, stats, grid_matrices)


def _assemble_result(t_out, Z_out, n_x, controller, output_fn, g, plant_input,
                     record, admissible, raise_on_violation, stats, grid_matrices=None) -> SimulationResult:
    """Recompute ``y, e, u, v`` (and the optional signals) at the output times.

    A scheduled controller's ``C_k, D_k`` come from ``grid_matrices`` (a
    :class:`_GridMatrices` of the integration, output times = grid) when given,
    else from ``controller.matrices`` at each output time.
    """
    X = np.ascontiguousarray(Z_out[:n_x])
    XK = np.ascontiguousarray(Z_out[n_x:])
    n_t = t_out.size
    Y = np.empty((output_fn(t_out[0], X[:, 0]).size, n_t))
    E = np.empty((controller.ninputs, n_t))
    U = np.empty((controller.noutputs, n_t))
    for i in range(n_t):
        Y[:, i] = output_fn(t_out[i], X[:, i])
        E[:, i] = g(t_out[i], Y[:, i])
    if controller.is_constant:
        A, B, C, D = controller.matrices(0.0, None, None)
        U[:] = C @ XK + D @ E                               # vectorized over time
    else:
        for i in range(n_t):
            if grid_matrices is not None:
                C, D = grid_matrices.output_matrices[i]
            else:
                _, _, C, D = controller.matrices(t_out[i], X[:, i], Y[:, i])
            U[:, i] = C @ XK[:, i] + D @ E[:, i]
    if plant_input is None:
        V = U
    else:
        V = np.column_stack([np.asarray(plant_input(t_out[i], U[:, i]), dtype=float).ravel()
                             for i in range(n_t)])
    # record and admissible in one pass over the output times: both often read the same p(t)
    records, checks = [], []
    for i in range(n_t if record is not None or admissible is not None else 0):
        if record is not None:
            records.append(np.atleast_1d(np.asarray(record(t_out[i], X[:, i], Y[:, i]), dtype=float)).ravel())
        if admissible is not None:
            checks.append(bool(admissible(t_out[i], X[:, i], Y[:, i])))
    recorded = None if record is None else np.column_stack(records)
    ok = None
    if admissible is not None:
        ok = np.array(checks)
        if raise_on_violation and not ok.all():
            i = int(np.argmin(ok))
            raise SimulationError(
                f"admissibility condition violated at t = {t_out[i]:.6g} s (first of "
                f"{int((~ok).sum())} of {n_t} output times), x = {np.array2string(X[:, i], precision=4)}; "
                "the trajectory left the set on which the controller was designed "
                "(e.g. the scheduling box)")
    return SimulationResult(t=t_out, x=X, xk=XK, u=U, plant_input=V, y=Y, e=E,
                            recorded=recorded, admissible=ok, stats=stats)
