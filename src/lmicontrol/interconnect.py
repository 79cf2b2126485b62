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


def _abcd(sys):
    sys = control.ss(sys)
    return (np.asarray(sys.A, float), np.asarray(sys.B, float),
            np.asarray(sys.C, float), np.asarray(sys.D, float))


def _block_diag_weight(weight: Weight, size: int):
    """(A, B, C, D) of ``weight * I_size`` for a proper weight (empty A if static)."""
    A, B, C, D = _abcd(weight.ss())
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
    A, B, C, D = _abcd(plant)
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
    Ar, Br, Cr, Dr = _block_diag_weight(Weight(tuple(remainder), weight.den, weight.name + "_rem"), p)
    # remainder acts on y = C x + D u
    return C_x + Dr @ C, D_u + Dr @ D, Ar, Br @ C, Br @ D, Cr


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
    Ag, Bg, Cg, Dg = _abcd(plant)
    n, p, m = Ag.shape[0], Cg.shape[0], Bg.shape[1]
    blocks_A, rows_Bw, rows_Bu = [Ag], [np.zeros((n, p))], [Bg]
    state_coupling = []  # (row-block index, matrix acting on x_G)
    z_rows = []          # (C on x_G, {block: C}, D_w, D_u)

    def add_block(A, Bw, Bu, from_xg=None):
        blocks_A.append(A)
        rows_Bw.append(Bw)
        rows_Bu.append(Bu)
        state_coupling.append((len(blocks_A) - 1, from_xg))
        return len(blocks_A) - 1

    if W1 is not None:
        A1, B1, C1, D1 = _block_diag_weight(W1, p)
        # x1' = A1 x1 + B1 (w - Cg xg - Dg u)
        k = add_block(A1, B1, -B1 @ Dg, -B1 @ Cg)
        z_rows.append((-D1 @ Cg, {k: C1}, D1, -D1 @ Dg))
    if W2 is not None:
        A2, B2, C2, D2 = _block_diag_weight(W2, m)
        k = add_block(A2, np.zeros((A2.shape[0], p)), B2, None)
        z_rows.append((np.zeros((m, n)), {k: C2}, np.zeros((m, p)), D2))
    if W3 is not None:
        if W3.is_proper:
            A3, B3, C3, D3 = _block_diag_weight(W3, p)
            k = add_block(A3, np.zeros((A3.shape[0], p)), B3 @ Dg, B3 @ Cg)
            z_rows.append((D3 @ Cg, {k: C3}, np.zeros((p, p)), D3 @ Dg))
        else:
            C_x, D_u, Ar, Brx, Bru, Cr = improper_weight_times_plant(W3, plant)
            blocks = {}
            if Ar.shape[0]:
                k = add_block(Ar, np.zeros((Ar.shape[0], p)), Bru, Brx)
                blocks = {k: Cr}
            z_rows.append((C_x, blocks, np.zeros((p, p)), D_u))

    sizes_x = [blk.shape[0] for blk in blocks_A]
    offsets = np.concatenate([[0], np.cumsum(sizes_x)])
    N = int(offsets[-1])
    A = np.zeros((N, N))
    for i, blk in enumerate(blocks_A):
        A[offsets[i]:offsets[i + 1], offsets[i]:offsets[i + 1]] = blk
    for i, from_xg in state_coupling:
        if from_xg is not None:
            A[offsets[i]:offsets[i + 1], :n] = from_xg
    Bw = np.vstack(rows_Bw)
    Bu = np.vstack(rows_Bu)

    C_rows, Dw_rows, Du_rows = [], [], []
    for C_xg, blocks, D_w, D_u in z_rows:
        row = np.zeros((C_xg.shape[0], N))
        row[:, :n] = C_xg
        for i, Cb in blocks.items():
            row[:, offsets[i]:offsets[i + 1]] = Cb
        C_rows.append(row)
        Dw_rows.append(D_w)
        Du_rows.append(D_u)
    # y = w - G u
    y_row = np.zeros((p, N))
    y_row[:, :n] = -Cg
    C_rows.append(y_row)
    Dw_rows.append(np.eye(p))
    Du_rows.append(-Dg)

    C = np.vstack(C_rows)
    D = np.hstack([np.vstack(Dw_rows), np.vstack(Du_rows)])
    n_z = C.shape[0] - p
    P = control.ss(A, np.hstack([Bw, Bu]), C, D)
    return P, {"n_w": p, "n_u": m, "n_z": n_z, "n_y": p}


def weighted_disturbance_plant(plant: control.StateSpace, n_disturbance: int,
                               W_control: Weight | None, W_output: Weight | None):
    """Generalized plant for output disturbance rejection (RTAC H-infinity design, section 6.3).

    ``plant`` has inputs ``[d, u]`` (``n_disturbance`` disturbances first) and
    outputs ``y``.  Errors ``z2 = W_control u`` and ``z3 = W_output y``; the
    measurement is ``y`` itself (noise-free, so D21 = 0).  With ``u = K y`` the
    map ``d -> y`` is the "sensitivity" ``S = (I - G K)^-1 H`` of section 6.3.
    """
    A, B, C, D = _abcd(plant)
    n, p = A.shape[0], C.shape[0]
    Bd, Bu = B[:, :n_disturbance], B[:, n_disturbance:]
    Dd, Du = D[:, :n_disturbance], D[:, n_disturbance:]
    m = Bu.shape[1]
    blocks = [(A, Bd, Bu)]
    couplings = [None]
    z_specs = []
    if W_control is not None:
        A2, B2, C2, D2 = _block_diag_weight(W_control, m)
        blocks.append((A2, np.zeros((A2.shape[0], n_disturbance)), B2))
        couplings.append(None)
        z_specs.append((np.zeros((m, n)), len(blocks) - 1, C2, np.zeros((m, n_disturbance)), D2))
    if W_output is not None:
        A3, B3, C3, D3 = _block_diag_weight(W_output, p)
        blocks.append((A3, B3 @ Dd, B3 @ Du))
        couplings.append(B3 @ C)
        z_specs.append((D3 @ C, len(blocks) - 1, C3, D3 @ Dd, D3 @ Du))
    sizes = [b[0].shape[0] for b in blocks]
    off = np.concatenate([[0], np.cumsum(sizes)])
    N = int(off[-1])
    Abig = np.zeros((N, N))
    for i, (Ai, _, _) in enumerate(blocks):
        Abig[off[i]:off[i + 1], off[i]:off[i + 1]] = Ai
        if couplings[i] is not None:
            Abig[off[i]:off[i + 1], :n] = couplings[i]
    Bw = np.vstack([b[1] for b in blocks])
    Bu_big = np.vstack([b[2] for b in blocks])
    C_rows, Dw_rows, Du_rows = [], [], []
    for C_x, i, Cb, D_w, D_u in z_specs:
        row = np.zeros((C_x.shape[0], N))
        row[:, :n] = C_x
        row[:, off[i]:off[i + 1]] = Cb
        C_rows.append(row)
        Dw_rows.append(D_w)
        Du_rows.append(D_u)
    y_row = np.zeros((p, N))
    y_row[:, :n] = C
    C_rows.append(y_row)
    Dw_rows.append(Dd)
    Du_rows.append(Du)
    P = control.ss(Abig, np.hstack([Bw, Bu_big]), np.vstack(C_rows),
                   np.hstack([np.vstack(Dw_rows), np.vstack(Du_rows)]))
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
    from .analysis.verify import closed_loop
    A, B, C, D = _abcd(plant)
    p, m = C.shape[0], B.shape[1] - n_disturbance
    C_ext = np.vstack([C, np.zeros((m, A.shape[0])), C])
    D_u = np.zeros((m, B.shape[1]))
    D_u[:, n_disturbance:] = np.eye(m)
    D_ext = np.vstack([D, D_u, D])
    extended = control.ss(A, B, C_ext, D_ext)
    return closed_loop(extended, controller, nmeas=p, ncon=m)
