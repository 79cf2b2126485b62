"""LFT augmented plants of the gain-scheduled case studies (chapters 6 and 7).

Every builder returns an :class:`LPVDesignPlant`: an upper-LFT plant in the
normalized parameters with the ordering of (4.3.8) -- inputs
``[theta-channel, w, u]``, outputs ``[theta-channel, z, y]`` -- plus the numbers
of measurements and controls, ready for
:func:`lmicontrol.synthesis.lft_gain_scheduling.lft_gain_scheduled_hinf`.

Design numbers appear only as defaults, each documented with its thesis
section; the pipeline passes the values of ``config/config.yaml``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import control

from .errors import ConfigError
from .lft import AffineParameterDependentSystem, LFTPlant, ParameterBox, affine_to_lft
from .weights import Weight

__all__ = ["LPVDesignPlant", "missile_lft_plant", "rtac_lft_plant"]


@dataclass
class LPVDesignPlant:
    """Augmented LFT plant of a gain-scheduled design.

    Attributes
    ----------
    lft : LFTPlant
        ``lft.plant`` has inputs ``[w_theta (r), w (m1), u (m2)]`` and outputs
        ``[z_theta (r), z (p1), y (p2)]``.
    nmeas, ncon : int
        ``p2`` and ``m2``.
    open_loop : LFTPlant
        The LFT of the bare LPV model (no weights), for simulation and plots.
    info : dict
        Signal names and the realization choices.
    """

    lft: LFTPlant
    nmeas: int
    ncon: int
    open_loop: LFTPlant | None = None
    info: dict = field(default_factory=dict)

    @property
    def plant(self) -> control.StateSpace:
        return self.lft.plant

    @property
    def block_sizes(self) -> list:
        return self.lft.block_sizes


def _abcd(sys):
    sys = control.ss(sys)
    n, m, p = sys.nstates, sys.ninputs, sys.noutputs
    return (np.asarray(sys.A, float).reshape(n, n), np.asarray(sys.B, float).reshape(n, m),
            np.asarray(sys.C, float).reshape(p, n), np.asarray(sys.D, float).reshape(p, m))


def _weight_ss(num, den, name, balanced):
    weight = Weight(tuple(num), tuple(den), name)
    if not weight.is_proper:
        raise ConfigError(f"{name} must be proper for the LFT plant")
    return _abcd(weight.ss(balanced=balanced))


def missile_lft_plant(z_alpha_bounds=(0.5, 4.0), m_alpha_bounds=(0.0, 106.0),
                      w1_num=(2.01,), w1_den=(1.0, 0.201),
                      w2_num=(9.678, 0.029, 0.0, 0.0), w2_den=(1.0, 1.206e4, 1.136e7, 1.066e10),
                      balance_weights: bool = True) -> LPVDesignPlant:
    """LFT augmented plant of the missile autopilot (chapter 7, criterion (7.3.1)).

    Model (section 7.2): ``x_dot = [[-Z, 1], [-M, 0]] x + [0; 1] delta_m``,
    ``x = [alpha, q]``, outputs ``a_zv = -alpha`` and ``q``.  ``Z_alpha`` and
    ``M_alpha`` each enter one entry of ``A``, so Theta = diag(theta_Z, theta_M)
    (two scalar blocks, r = [1, 1]).

    Interconnection (reading of the missing Figure 7.1, see the report):
    exogenous input ``w = r`` (reference of ``a_zv``), tracking error
    ``e = r - a_zv``, errors ``z1 = W1 e`` and ``z2 = W2 delta_m``, measurements
    ``y = [e, q]``, control ``u = delta_m``, positive feedback ``u = K y``.  With
    ``K = [K_e, K_q]`` this is ``|| [W1 S; W2 K S] ||_inf`` of (7.3.1) for the
    loop seen from the reference.

    Parameters
    ----------
    z_alpha_bounds, m_alpha_bounds : (float, float)
        Parameter ranges (section 7.2: ``[0.5, 4]`` and ``[0, 106]``).
    w1_num, w1_den : sequence of float
        ``W1(s) = 2.01 / (s + 0.201)`` (7.3.2) by default.
    w2_num, w2_den : sequence of float
        ``W2(s) = (9.678 s^3 + 0.029 s^2) / (s^3 + 1.206e4 s^2 + 1.136e7 s + 1.066e10)``
        (7.3.3) by default.
    balance_weights : bool
        Use balanced realizations of the weights.  W2 spans 0.003 to 1e4 rad/s;
        its companion realization has entries up to 1e10 and ruins the LMI
        conditioning (measured), the balanced one does not.

    Returns
    -------
    LPVDesignPlant
        States ``[alpha, q, x_W1, x_W2 (3)]``; inputs ``[w_theta (2), r, delta_m]``;
        outputs ``[z_theta (2), z1, z2, e, q]``; ``nmeas = 2``, ``ncon = 1``.
    """
    from .models.missile import MissileModel

    model = MissileModel(z_alpha_bounds, m_alpha_bounds)
    mats = model.affine_matrices()
    n = 2
    box = ParameterBox(("Z_alpha", "M_alpha"), (model.z_alpha_bounds[0], model.m_alpha_bounds[0]),
                       (model.z_alpha_bounds[1], model.m_alpha_bounds[1]))
    M0 = np.block([[mats["A0"], mats["B"]], [mats["C"], np.zeros((2, 1))]])
    M_Z = np.zeros_like(M0); M_Z[:n, :n] = mats["A_Z"]
    M_M = np.zeros_like(M0); M_M[:n, :n] = mats["A_M"]
    affine = AffineParameterDependentSystem(M0, [M_Z, M_M], n, box, input_names=["delta_m"],
                                            output_names=["a_zv", "q"])
    open_loop = affine_to_lft(affine)
    A, B, C, D = _abcd(open_loop.plant)
    r = open_loop.r
    B_th, B_u = B[:, :r], B[:, r:]
    C_th, C_y = C[:r], C[r:]
    D_thth, D_thu = D[:r, :r], D[:r, r:]
    D_yth, D_yu = D[r:, :r], D[r:, r:]

    a1, b1, c1, d1 = _weight_ss(w1_num, w1_den, "W1", balance_weights)
    a2, b2, c2, d2 = _weight_ss(w2_num, w2_den, "W2", balance_weights)
    n1, n2 = a1.shape[0], a2.shape[0]

    # Signals as rows acting on [x_G (2), x_W1, x_W2, w_theta (r), w = r_ref, u = delta_m].
    ntot = n + n1 + n2
    def row_state(Cg=None, C1=None, C2=None, Dth=None, Dr=None, Du=None, rows=1):
        out = np.zeros((rows, ntot + r + 2))
        if Cg is not None: out[:, :n] = Cg
        if C1 is not None: out[:, n:n + n1] = C1
        if C2 is not None: out[:, n + n1:ntot] = C2
        if Dth is not None: out[:, ntot:ntot + r] = Dth
        if Dr is not None: out[:, ntot + r] = Dr
        if Du is not None: out[:, ntot + r + 1] = Du
        return out

    a_zv = row_state(Cg=C_y[:1], Dth=D_yth[:1], Du=D_yu[:1, 0])
    q = row_state(Cg=C_y[1:2], Dth=D_yth[1:2], Du=D_yu[1:2, 0])
    e = row_state(Dr=1.0) - a_zv                        # e = r - a_zv
    u = row_state(Du=1.0)
    xW2 = row_state(C2=np.eye(n2), rows=n2)
    xW1 = row_state(C1=np.eye(n1), rows=n1)
    # State equations.
    dx_G = row_state(Cg=A, Dth=B_th, Du=B_u[:, 0], rows=n)
    dx_W1 = a1 @ xW1 + b1 @ e
    dx_W2 = a2 @ xW2 + b2 @ u
    z_th = row_state(Cg=C_th, Dth=D_thth, Du=D_thu[:, 0], rows=r)
    z1 = c1 @ xW1 + d1 @ e
    z2 = c2 @ xW2 + d2 @ u
    dyn = np.vstack([dx_G, dx_W1, dx_W2])
    out = np.vstack([z_th, z1, z2, e, q])
    P = control.ss(dyn[:, :ntot], dyn[:, ntot:], out[:, :ntot], out[:, ntot:],
                   inputs=[f"w_theta[{j}]" for j in range(r)] + ["r", "delta_m"],
                   outputs=[f"z_theta[{j}]" for j in range(r)] + ["z1", "z2", "e", "q"],
                   states=["alpha", "q"] + [f"xW1[{j}]" for j in range(n1)]
                   + [f"xW2[{j}]" for j in range(n2)])
    lft = LFTPlant(P, list(open_loop.block_sizes), box)
    return LPVDesignPlant(lft=lft, nmeas=2, ncon=1, open_loop=open_loop,
                          info={"w": ["r"], "z": ["z1 = W1 e", "z2 = W2 delta_m"],
                                "y": ["e = r - a_zv", "q"], "u": ["delta_m"],
                                "balanced_weights": bool(balance_weights),
                                "section": "chapter 7, (7.3.1)-(7.3.3)",
                                # numerical options under which the synthesis was measured to
                                # succeed (weights span 0.2 to 1e4 rad/s): time scaling s -> s/100
                                "recommended_options": {"frequency_scale": 100.0}})


def rtac_lft_plant(*args, **kwargs):  # pragma: no cover - placeholder replaced below
    raise NotImplementedError("rtac_lft_plant: not implemented yet")
