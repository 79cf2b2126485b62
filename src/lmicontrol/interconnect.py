"""Augmented (generalized) plants for H-infinity synthesis.

Convention for every plant built here (python-control ``hinfsyn`` style):
inputs ``[w, u]``, outputs ``[z, y]``, and the controller closes the loop as
``u = K y`` (positive feedback).  Each builder returns the plant and a ``sizes``
dict with ``n_w``, ``n_u``, ``n_z``, ``n_y``.
"""
from __future__ import annotations

import numpy as np
import control

from .errors import ConfigError
from .weights import Weight


def weight_blocks(weight: Weight, size: int):
    """``(A, B, C, D)`` of ``weight * I_size`` for a proper scalar weight (empty ``A`` if static).

    The same scalar weight on every one of ``size`` channels (the diagonal weights of
    the thesis, e.g. (5.4.5)), as block-diagonal Kronecker products of its realization.
    """
    A, B, C, D = control.ssdata(weight.ss())
    eye = np.eye(size)
    return np.kron(eye, A), np.kron(eye, B), np.kron(eye, C), np.kron(eye, D)


def improper_weight_times_plant(weight: Weight, plant: control.StateSpace):
    """Exact realization of ``weight(s) * plant(s)`` for an improper scalar weight.

    The weight is split by polynomial division into ``q(s) + r(s)/d(s)``.  The
    polynomial part acts on the plant's own state through its Markov parameters,
    ``s^k G(s) = C A^k (sI - A)^-1 B + sum_{j<k} C A^j B s^(k-1-j)``, which is
    proper exactly when ``D = 0`` and ``C A^j B = 0`` for ``j <= deg q - 2``
    (relative degree of the plant at least ``deg q``).  The proper remainder is a
    cascade with new states.  No fast poles are added (section 5.4.1, W3).

    Returns
    -------
    (C_x, D_u, A_r, B_rx, B_ru, C_r)
        The weighted output is ``C_x x + D_u u + C_r x_r`` where ``x`` is the
        plant state and ``x_r`` the remainder's own state,
        ``x_r' = A_r x_r + B_rx x + B_ru u`` (empty when the remainder is zero).
    """
    A, B, C, D = control.ssdata(plant)
    quotient, remainder = np.polydiv(np.asarray(weight.num), np.asarray(weight.den))
    quotient = np.atleast_1d(quotient)
    degree = len(quotient) - 1
    if degree >= 1 and np.any(np.abs(D) > 0):
        raise ConfigError(f"improper weight {weight.name} needs a strictly proper plant (D = 0)")
    markov = [C @ np.linalg.matrix_power(A, j) @ B for j in range(max(degree - 1, 0))]
    scale = max(1.0, np.linalg.norm(C) * np.linalg.norm(B))
    if any(np.linalg.norm(mk) > 1e-10 * scale for mk in markov):
        raise ConfigError(
            f"improper weight {weight.name} (degree excess {degree}) times the plant is not proper: "
            f"the plant's relative degree is below {degree}")
    coeffs = quotient[::-1]  # ascending powers
    C_x = sum(c * C @ np.linalg.matrix_power(A, k) for k, c in enumerate(coeffs))
    if degree >= 1:
        D_u = sum(c * C @ np.linalg.matrix_power(A, k - 1) @ B for k, c in enumerate(coeffs) if k >= 1)
    else:
        D_u = coeffs[0] * D
    remainder = np.trim_zeros(np.atleast_1d(remainder), "f")
    p = C.shape[0]
    if remainder.size == 0 or np.all(remainder == 0):
        empty = np.zeros((0, 0))
        return C_x, D_u, empty, np.zeros((0, A.shape[0])), np.zeros((0, B.shape[1])), np.zeros((p, 0))
    Ar, Br, Cr, Dr = weight_blocks(Weight(tuple(remainder), weight.den, weight.name + "_rem"), p)
    # remainder acts on y = C x + D u
    return C_x + Dr @ C, D_u + Dr @ D, Ar, Br @ C, Br @ D, Cr


def _assemble_generalized_plant(plant_blocks, z_rows, y_row) -> control.StateSpace:
    """State-space generalized plant from blocks driven by the plant state.

    ``plant_blocks[0] = (A_G, Bw_G, Bu_G, None)`` is the plant itself; every
    further block ``(A_i, Bw_i, Bu_i, F_i)`` has ``x_i' = A_i x_i + F_i x_G +
    Bw_i w + Bu_i u`` (``F_i`` None for no coupling).  Each output row group is
    ``(C_xG, {block index: C_block}, D_w, D_u)``; ``y_row`` is
    ``(C_xG, D_w, D_u)``.  Inputs ``[w, u]``, outputs ``[z, y]``.
    """
    n = plant_blocks[0][0].shape[0]
    offsets = np.concatenate([[0], np.cumsum([blk[0].shape[0] for blk in plant_blocks])]).astype(int)
    N = int(offsets[-1])
    A = np.zeros((N, N))
    for i, (A_i, _, _, from_xg) in enumerate(plant_blocks):
        A[offsets[i]:offsets[i + 1], offsets[i]:offsets[i + 1]] = A_i
        if from_xg is not None:
            A[offsets[i]:offsets[i + 1], :n] = from_xg
    Bw = np.vstack([blk[1] for blk in plant_blocks])
    Bu = np.vstack([blk[2] for blk in plant_blocks])
    C_rows, Dw_rows, Du_rows = [], [], []
    for C_xg, blocks, D_w, D_u in [*z_rows, (y_row[0], {}, y_row[1], y_row[2])]:
        row = np.zeros((C_xg.shape[0], N))
        row[:, :n] = C_xg
        for i, C_block in blocks.items():
            row[:, offsets[i]:offsets[i + 1]] = C_block
        C_rows.append(row)
        Dw_rows.append(D_w)
        Du_rows.append(D_u)
    return control.ss(A, np.hstack([Bw, Bu]), np.vstack(C_rows),
                      np.hstack([np.vstack(Dw_rows), np.vstack(Du_rows)]))


def mixed_sensitivity_plant(plant: control.StateSpace, W1: Weight | None = None,
                            W2: Weight | None = None, W3: Weight | None = None):
    """Generalized plant of the mixed-sensitivity problem ``||[W1 S; W2 K S; W3 T]||_inf`` (section 5.4.1).

    Signals: reference ``w`` (``p`` channels), control ``u`` (``m`` channels),
    ``e = w - G u``; errors ``z1 = W1 e``, ``z2 = W2 u``, ``z3 = W3 G u``; measurement ``y = e``.
    With ``u = K y`` the closed loop is ``[W1 S; W2 K S; W3 T]`` where
    ``S = (I + G K)^-1`` and ``T = G K S``.  Each scalar weight is applied on
    every channel (diagonal weights as in the thesis).  ``W3`` may be improper.

    States are ordered ``[x_G, x_W1, x_W2, x_W3]``.
    """
    Ag, Bg, Cg, Dg = control.ssdata(plant)
    n, p, m = Ag.shape[0], Cg.shape[0], Bg.shape[1]
    blocks = [(Ag, np.zeros((n, p)), Bg, None)]
    z_rows = []
    if W1 is not None:
        A1, B1, C1, D1 = weight_blocks(W1, p)
        # x1' = A1 x1 + B1 (w - Cg xg - Dg u)
        blocks.append((A1, B1, -B1 @ Dg, -B1 @ Cg))
        z_rows.append((-D1 @ Cg, {len(blocks) - 1: C1}, D1, -D1 @ Dg))
    if W2 is not None:
        A2, B2, C2, D2 = weight_blocks(W2, m)
        blocks.append((A2, np.zeros((A2.shape[0], p)), B2, None))
        z_rows.append((np.zeros((m, n)), {len(blocks) - 1: C2}, np.zeros((m, p)), D2))
    if W3 is not None:
        if W3.is_proper:
            A3, B3, C3, D3 = weight_blocks(W3, p)
            blocks.append((A3, np.zeros((A3.shape[0], p)), B3 @ Dg, B3 @ Cg))
            z_rows.append((D3 @ Cg, {len(blocks) - 1: C3}, np.zeros((p, p)), D3 @ Dg))
        else:
            C_x, D_u, Ar, Brx, Bru, Cr = improper_weight_times_plant(W3, plant)
            remainder = {}
            if Ar.shape[0]:
                blocks.append((Ar, np.zeros((Ar.shape[0], p)), Bru, Brx))
                remainder = {len(blocks) - 1: Cr}
            z_rows.append((C_x, remainder, np.zeros((p, p)), D_u))
    P = _assemble_generalized_plant(blocks, z_rows, (-Cg, np.eye(p), -Dg))   # y = w - G u
    return P, {"n_w": p, "n_u": m, "n_z": P.noutputs - p, "n_y": p}


def weighted_disturbance_plant(plant: control.StateSpace, n_disturbance: int,
                               W_control: Weight | None, W_output: Weight | None):
    """Generalized plant for output disturbance rejection (RTAC H-infinity design, section 6.3).

    ``plant`` has inputs ``[d, u]`` (``n_disturbance`` disturbances first) and
    outputs ``y``.  Errors ``z2 = W_control u`` and ``z3 = W_output y``; the
    measurement is ``y`` itself (noise-free, so D21 = 0).  With ``u = K y`` the
    map ``d -> y`` is the "sensitivity" ``S = (I - G K)^-1 H`` of section 6.3.
    """
    A, B, C, D = control.ssdata(plant)
    n, p = A.shape[0], C.shape[0]
    Bd, Bu = B[:, :n_disturbance], B[:, n_disturbance:]
    Dd, Du = D[:, :n_disturbance], D[:, n_disturbance:]
    m = Bu.shape[1]
    blocks = [(A, Bd, Bu, None)]
    z_rows = []
    if W_control is not None:
        A2, B2, C2, D2 = weight_blocks(W_control, m)
        blocks.append((A2, np.zeros((A2.shape[0], n_disturbance)), B2, None))
        z_rows.append((np.zeros((m, n)), {len(blocks) - 1: C2}, np.zeros((m, n_disturbance)), D2))
    if W_output is not None:
        A3, B3, C3, D3 = weight_blocks(W_output, p)
        blocks.append((A3, B3 @ Dd, B3 @ Du, B3 @ C))
        z_rows.append((D3 @ C, {len(blocks) - 1: C3}, D3 @ Dd, D3 @ Du))
    P = _assemble_generalized_plant(blocks, z_rows, (C, Dd, Du))
    return P, {"n_w": n_disturbance, "n_u": m, "n_z": P.noutputs - p, "n_y": p}


def feedback_loops(plant: control.StateSpace, controller: control.StateSpace):
    """Sensitivity ``S = (I + G K)^-1``, ``K S`` and ``T = G K S`` for the error-feedback loop ``u = K (r - y)``.

    Returns a dict of python-control systems.
    """
    loop = plant * controller
    p = plant.noutputs
    identity = control.ss(np.zeros((0, 0)), np.zeros((0, p)), np.zeros((p, 0)), np.eye(p))
    S = control.feedback(identity, loop, sign=-1)
    T = control.feedback(loop, identity, sign=-1)
    KS = controller * S
    return {"S": S, "T": T, "KS": KS, "L": loop}


def disturbance_closed_loop(plant: control.StateSpace, controller: control.StateSpace, n_disturbance: int):
    """Closed loop ``d -> [y; u]`` of ``plant`` (inputs ``[d, u]``, outputs ``y``) with ``u = K y``.

    Positive feedback, as for every controller of this library; used for the
    RTAC's "sensitivity" ``S = (I - G K)^-1 H`` (section 6.3) and its impulse response.
    """
    A, B, C, D = control.ssdata(plant)
    p, m = C.shape[0], B.shape[1] - n_disturbance
    C_ext = np.vstack([C, np.zeros((m, A.shape[0])), C])
    D_u = np.zeros((m, B.shape[1]))
    D_u[:, n_disturbance:] = np.eye(m)
    D_ext = np.vstack([D, D_u, D])
    extended = control.ss(A, B, C_ext, D_ext)
    return closed_loop(extended, controller, nmeas=p, ncon=m)


# --------------------------------------------------------------------------- closing loops
def partition_plant(P, nmeas: int, ncon: int):
    """Split a generalized plant into its blocks.

    Returns
    -------
    dict
        Keys ``A, B1, B2, C1, C2, D11, D12, D21, D22`` (numpy arrays) and the
        sizes ``n, m1, m2, p1, p2`` (``m2 = ncon``, ``p2 = nmeas``).

    Raises
    ------
    ValueError
        If ``nmeas``/``ncon`` are not between 1 and the number of outputs/inputs.
    """
    A, B, C, D = control.ssdata(P)
    p, m = D.shape
    if not (0 < ncon <= m) or not (0 < nmeas <= p):
        raise ValueError(f"partition_plant: need 0 < ncon <= {m} and 0 < nmeas <= {p}, "
                         f"got ncon={ncon}, nmeas={nmeas}")
    m1, p1 = m - ncon, p - nmeas
    return dict(A=A, B1=B[:, :m1], B2=B[:, m1:], C1=C[:p1], C2=C[p1:],
                D11=D[:p1, :m1], D12=D[:p1, m1:], D21=D[p1:, :m1], D22=D[p1:, m1:],
                n=A.shape[0], m1=m1, m2=ncon, p1=p1, p2=nmeas)


def closed_loop(P, K, nmeas: int, ncon: int) -> control.StateSpace:
    """Lower LFT ``F_l(P, K)`` with positive feedback ``u = K y``.

    Parameters
    ----------
    P : control.StateSpace
        Generalized plant, inputs ``[w, u]``, outputs ``[z, y]``.
    K : control.StateSpace or array_like
        Controller with ``nmeas`` inputs and ``ncon`` outputs (a static gain
        matrix of shape ``(ncon, nmeas)`` is accepted).
    nmeas, ncon : int
        Number of measurements ``y`` (last outputs of ``P``) and controls
        ``u`` (last inputs of ``P``).

    Returns
    -------
    control.StateSpace
        Closed loop from ``w`` to ``z``; state ``[x_P; x_K]`` (full, non-minimal
        realization, so that it certifies internal stability).

    Raises
    ------
    ValueError
        On dimension mismatch or an ill-posed loop (``I - D22 DK`` singular).
    """
    pp = partition_plant(P, nmeas, ncon)
    if isinstance(K, control.StateSpace) or isinstance(K, control.TransferFunction):
        AK, BK, CK, DK = control.ssdata(K)
    else:
        DK = np.atleast_2d(np.asarray(K, float))
        AK = np.zeros((0, 0)); BK = np.zeros((0, DK.shape[1])); CK = np.zeros((DK.shape[0], 0))
    if DK.shape != (ncon, nmeas):
        raise ValueError(f"closed_loop: controller must have {nmeas} inputs and {ncon} outputs, "
                         f"got {DK.shape[1]} inputs and {DK.shape[0]} outputs")
    A, B1, B2, C1, C2 = pp["A"], pp["B1"], pp["B2"], pp["C1"], pp["C2"]
    D11, D12, D21, D22 = pp["D11"], pp["D12"], pp["D21"], pp["D22"]
    # Solve u = DK y + CK xK, y = C2 x + D21 w + D22 u  ->  u = E (DK C2 x + CK xK + DK D21 w)
    Fm = np.eye(ncon) - DK @ D22
    if np.linalg.cond(Fm) > 1e12:
        raise ValueError("closed_loop: feedback loop is ill-posed (I - DK D22 is singular)")
    E = np.linalg.inv(Fm)
    Ux = E @ DK @ C2          # u = Ux x + Uk xK + Uw w
    Uk = E @ CK
    Uw = E @ DK @ D21
    Yx = C2 + D22 @ Ux        # y = Yx x + Yk xK + Yw w
    Yk = D22 @ Uk
    Yw = D21 + D22 @ Uw
    Acl = np.block([[A + B2 @ Ux, B2 @ Uk], [BK @ Yx, AK + BK @ Yk]])
    Bcl = np.vstack([B1 + B2 @ Uw, BK @ Yw])
    Ccl = np.hstack([C1 + D12 @ Ux, D12 @ Uk])
    Dcl = D11 + D12 @ Uw
    return control.ss(Acl, Bcl, Ccl, Dcl)
