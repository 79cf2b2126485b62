"""Time- and frequency-domain figures of merit of closed loops."""
from __future__ import annotations

import numpy as np
import control


def settling_time(t, y, final=None, band: float = 0.02) -> float:
    """First time after which ``y`` stays within ``band`` (relative) of its final value.

    ``band`` is relative to the size of the transient ``|final - y[0]|`` (or to
    the peak ``|y|`` when final and initial values coincide, as for impulse
    responses).  Returns ``nan`` when the signal never settles in the window,
    i.e. when it is still outside the band at the last sample.
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    final = y[-1] if final is None else float(final)
    scale = abs(final - y[0])
    if scale < 1e-12 * max(1.0, np.max(np.abs(y))):
        scale = np.max(np.abs(y - final))
    if scale == 0:
        return 0.0
    outside = np.abs(y - final) > band * scale
    if outside[-1]:
        return float("nan")
    if not outside.any():
        return float(t[0])
    return float(t[np.nonzero(outside)[0][-1] + 1])


def step_response_traces(system: control.StateSpace, amplitude, t: np.ndarray):
    """Response of ``system`` to a constant input ``amplitude`` (vector) applied at t = 0."""
    amplitude = np.atleast_1d(np.asarray(amplitude, float))
    u = np.repeat(amplitude[:, None], t.size, axis=1)
    resp = control.forced_response(system, T=t, U=u)
    return np.atleast_2d(resp.outputs)


def bandwidth_crossing(omega: np.ndarray, gain: np.ndarray, level: float = 1.0) -> float:
    """Highest frequency at which ``gain`` crosses ``level`` from above (``nan`` if it never does)."""
    above = gain >= level
    idx = np.nonzero(above[:-1] & ~above[1:])[0]
    if idx.size == 0:
        return float("nan")
    i = idx[-1]
    # log-log interpolation between the samples around the crossing
    lw = np.interp(np.log(level), np.log([gain[i + 1], gain[i]]), np.log([omega[i + 1], omega[i]]))
    return float(np.exp(lw))
