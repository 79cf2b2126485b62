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


def _weight_ss(num, den, name, balanced):
    weight = Weight(tuple(num), tuple(den), name)
    if not weight.is_proper:
        raise ConfigError(f"{name} must be proper for the LFT plant")
    return control.ssdata(weight.ss(balanced=balanced))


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
    A, B, C, D = control.ssdata(open_loop.plant)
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


def rtac_lft_plant(params=None, p1_bounds=(0.1, 1.0), p2_bounds=(-20.0, 20.0),
                   w3_inverse_num=(8.0, 0.8), w3_inverse_den=(1.0, 10.0), wn_inverse=1000.0,
                   balance_weights: bool = True, noise: str = "both") -> LPVDesignPlant:
    """LFT augmented plant of the RTAC gain-scheduled design (section 6.4).

    Model (6.2.3): ``E(p1) x_dot = A(p2) x + B [F; N]``, ``x = [theta, z, theta_dot, z_dot]``,
    ``p1 = cos(theta)`` in ``[0.1, 1]``, ``p2 = theta_dot sin(theta)`` in ``[-20, 20]``
    (Table 6.2).  ``p1`` enters ``E`` through ``[[0, m e], [m e, 0]]`` (rank 2), so
    ``E(p1)^-1`` is represented exactly with a repeated block ``theta_1 I_2`` and a
    nonzero ``D_theta_theta`` (:func:`lmicontrol.lft.affine_to_lft`); ``p2`` enters
    one entry of ``A`` (scalar block).  Theta = blockdiag(theta_1 I_2, theta_2).

    Interconnection (reading of the missing Figures 6.8-6.9, see the report):
    exogenous inputs ``w = [d, n_theta, n_z]`` (``d = F`` the disturbance force,
    ``n`` measurement noise), errors ``z = [W3 theta, W3 z]``, measurements
    ``y = [theta + Wn n_theta, z + Wn n_z]``, control ``u = N`` (``noise="both"``).
    The thesis says Wn was added to make ``m1 = p1`` (= 2), i.e. a single noise
    channel; where it enters is not stated: ``noise="theta"`` (``y = [theta + Wn n,
    z]``), ``"z"`` or ``"common"`` (``y = [theta, z] + Wn [n; n]``).  The reading
    does not change the conclusions measured in ``benchmarks/lft_results.md``: the
    noise enters neither (4.3.9) nor the obstruction below.

    No LFT certificate covers the box of Table 6.2 (any gamma, any scaling
    form, any noise reading): the cart row of (6.2.3) at ``s = j omega0``
    (``omega0 = sqrt(k / (M + m)) = 11.31`` rad/s) reads
    ``m e (j omega0 p1 - p2) theta_dot = F`` and vanishes for the *complex*
    value ``p2 = j omega0 p1`` -- the cart mode is then uncontrollable from N and
    a pole of every closed loop, while the scaled small-gain certificate covers
    complex Theta.  At ``p1 = 0.1`` that needs only ``|theta_2| = 0.057``.

    Parameters
    ----------
    params : RTACParameters, optional
        Table 6.1 by default.
    p1_bounds, p2_bounds : (float, float)
        Table 6.2.
    w3_inverse_num, w3_inverse_den : sequence of float
        ``W3^-1 = 8 (s + 0.1) / (s + 10)`` (section 6.4.1).
    wn_inverse : float
        ``Wn^-1 = 1000`` (section 6.4.1), i.e. noise gain ``Wn = 1e-3``.
    balance_weights : bool
    noise : {"both", "theta", "z", "common"}
        Where the measurement noise enters (see above); ``"both"`` (two channels,
        m1 = 3) is the default reading, the other three have m1 = p1 = 2.

    Returns
    -------
    LPVDesignPlant
        States ``[theta, z, theta_dot, z_dot, x_W3theta, x_W3z]``; inputs
        ``[w_theta (3), d, noise (2 or 1), N]``; ``nmeas = 2``, ``ncon = 1``.
    """
    from .models.rtac import RTAC

    model = RTAC(params)
    E0, A0, B = model.descriptor_matrices(0.0, 0.0)
    E1 = model.descriptor_matrices(1.0, 0.0)[0] - E0
    A2 = model.descriptor_matrices(0.0, 1.0)[1] - A0
    n = 4
    C = np.hstack([np.eye(2), np.zeros((2, 2))])
    M0 = np.block([[A0, B], [C, np.zeros((2, 2))]])
    M_p2 = np.zeros_like(M0)
    M_p2[:n, :n] = A2
    box = ParameterBox(("p1", "p2"), (p1_bounds[0], p2_bounds[0]), (p1_bounds[1], p2_bounds[1]))
    affine = AffineParameterDependentSystem(M0, [np.zeros_like(M0), M_p2], n, box, E0,
                                            [E1, np.zeros((n, n))], input_names=["F", "N"],
                                            output_names=["theta", "z"])
    open_loop = affine_to_lft(affine)
    A, Bl, Cl, Dl = control.ssdata(open_loop.plant)
    r = open_loop.r
    if not wn_inverse > 0:
        raise ConfigError("wn_inverse must be > 0")
    wn = 1.0 / float(wn_inverse)
    noise_channels = {"both": ["n_theta", "n_z"], "theta": ["n_theta"], "z": ["n_z"], "common": ["n"]}
    if noise not in noise_channels:
        raise ConfigError(f"rtac_lft_plant: noise must be one of {sorted(noise_channels)}, not {noise!r}")
    # noise columns: G (2 x nn) with y = [theta, z] + wn * G n
    G_noise = {"both": np.eye(2), "theta": np.array([[1.0], [0.0]]), "z": np.array([[0.0], [1.0]]),
               "common": np.ones((2, 1))}[noise]
    nn = G_noise.shape[1]
    # W3 = (W3^-1)^-1, one copy per output.
    a3, b3, c3, d3 = _weight_ss(w3_inverse_den, w3_inverse_num, "W3", balance_weights)
    n3 = a3.shape[0]
    nw = 2 * n3
    ntot = n + nw
    # Columns: [x (4), x_W3 (2 n3), w_theta (r), d, noise (nn), N]
    ncol = ntot + r + 2 + nn
    def rows(k):
        return np.zeros((k, ncol))
    x_rows = rows(n); x_rows[:, :n] = np.eye(n)
    # open-loop signals in terms of the columns
    def ol(Crow, Drow):
        out = rows(Crow.shape[0])
        out[:, :n] = Crow
        out[:, ntot:ntot + r] = Drow[:, :r]
        out[:, ntot + r] = Drow[:, r]          # F = d
        out[:, ntot + r + 1 + nn] = Drow[:, r + 1]  # N
        return out
    dx = ol(A, Bl)
    z_th = ol(Cl[:r], Dl[:r])
    y_ol = ol(Cl[r:], Dl[r:])                   # [theta, z]
    dW, zW = [], []
    for j in range(2):
        xw = rows(n3); xw[:, n + j * n3:n + (j + 1) * n3] = np.eye(n3)
        dW.append(a3 @ xw + b3 @ y_ol[j:j + 1])
        zW.append(c3 @ xw + d3 @ y_ol[j:j + 1])
    y_noise = rows(2); y_noise[:, ntot + r + 1:ntot + r + 1 + nn] = wn * G_noise
    y = y_ol + y_noise
    dyn = np.vstack([dx] + dW)
    out = np.vstack([z_th] + zW + [y])
    P = control.ss(dyn[:, :ntot], dyn[:, ntot:], out[:, :ntot], out[:, ntot:],
                   inputs=[f"w_theta[{j}]" for j in range(r)] + ["d"] + noise_channels[noise] + ["N"],
                   outputs=[f"z_theta[{j}]" for j in range(r)] + ["z1", "z2", "y_theta", "y_z"],
                   states=["theta", "z", "theta_dot", "z_dot"] + [f"xW3[{j}]" for j in range(nw)])
    lft = LFTPlant(P, list(open_loop.block_sizes), box)
    return LPVDesignPlant(lft=lft, nmeas=2, ncon=1, open_loop=open_loop,
                          info={"w": ["d = F"] + noise_channels[noise], "z": ["W3 theta", "W3 z"],
                                "y": {"both": ["theta + Wn n_theta", "z + Wn n_z"],
                                      "theta": ["theta + Wn n_theta", "z"],
                                      "z": ["theta", "z + Wn n_z"],
                                      "common": ["theta + Wn n", "z + Wn n"]}[noise], "u": ["N"],
                                "noise": noise,
                                "balanced_weights": bool(balance_weights),
                                "section": "6.4, (6.2.3), Tables 6.1-6.2",
                                # measured (benchmarks/lft_results.md): no LFT certificate covers
                                # Table 6.2 (complex p2 = j w0 p1 makes the cart mode uncontrollable);
                                # the thesis form with s -> s/10 and an a-priori gamma ladder gives a
                                # controller that passes the frozen check on the whole box
                                "recommended_options": {"scaling_form": "thesis", "frequency_scale": 10.0,
                                                        "gamma_ladder": [1.1, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0]}})
