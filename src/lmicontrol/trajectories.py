"""Parameter trajectories for the simulations of gain-scheduled controllers (generic shapes).

The trajectories of each case study are assembled from these in its module
(:func:`lmicontrol.cases.manipulator.spiral`, :func:`lmicontrol.cases.missile.trajectories`).
:func:`repeat_last` memoizes a trajectory (or any pure function of one array) on its
last argument, for an integrator that evaluates it several times at one time.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .errors import ConfigError


def damped_spiral(t, offset: float, amplitude: float, decay: float, omega: float, phase: str):
    """``offset + amplitude exp(-decay t) trig(omega t)``, ``trig`` = ``phase`` (``"cos"`` or ``"sin"``).

    The shape of trajectory 1 of section 7.3.2 and of Figure 5.24.
    """
    trig = {"cos": np.cos, "sin": np.sin}[phase]
    return offset + amplitude * np.exp(-decay * np.asarray(t)) * trig(omega * np.asarray(t))


def piecewise_linear(t, times, values):
    """Linear interpolation through ``(times, values)``, constant outside; corners at the breakpoints."""
    times, values = np.asarray(times, float), np.asarray(values, float)
    if times.shape != values.shape or times.size < 2:
        raise ConfigError("piecewise-linear trajectory needs matching 'times' and values with >= 2 points")
    if (times[..., 1:] - times[..., :-1] <= 0).any():
        raise ConfigError(f"piecewise-linear trajectory: times {times.tolist()} must be strictly increasing")
    return np.interp(np.asarray(t, float), times, values)


def repeat_last(function: Callable) -> Callable:
    """``function`` memoized on its last argument: called again only when the argument changes.

    The argument is compared as a float64 array, shape and bytes (so ``-0.0``
    and ``0.0`` count as different, ``NaN`` as equal to itself): the memoized
    function returns exactly what ``function`` would.  An implicit integrator
    evaluates an exogenous trajectory ``p(t)`` several times at one time (the
    plant, the controller's scheduling and every iteration of a step); a
    controller's ``matrices(rho)`` repeats while ``rho`` does.

    Parameters
    ----------
    function : callable
        A pure function of one argument convertible to a float array.

    Returns
    -------
    callable
        The memoized function.  It returns the stored object itself: do not
        modify the value in place.
    """
    last_key, last_value = None, None

    def memoized(arg):
        nonlocal last_key, last_value
        a = np.asarray(arg, dtype=float)
        key = (a.shape, a.tobytes())
        if key != last_key:
            last_value = function(arg)
            last_key = key
        return last_value

    memoized.__wrapped__ = function
    return memoized
