"""quadstab (5.4.21) on stiff polytopes: Lyapunov rescaling and the exact certificate."""
import numpy as np
import pytest

from lmicontrol.errors import ConfigError, InfeasibleError
from lmicontrol.analysis.quadratic_stability import lyapunov_derivative, quadratic_stability


def stiff_polytope(n_vertices=4, seed=0, spread=(1e5, 1e2, 1.0, 1e-3), coupling=0.1):
    """``S (-D + N_i) S^-1`` with decay rates ``D`` over eight decades; ``Q = S S^T`` is a common certificate.

    ``N_i`` couples modes j, k with ``|N_jk| <= coupling sqrt(D_j D_k)`` (Gershgorin: ``-D + N_i`` has a
    negative definite symmetric part), ``S`` is a fixed non-normal similarity.
    """
    rng = np.random.default_rng(seed)
    d = np.asarray(spread, float)
    n = d.size
    scale = np.sqrt(np.outer(d, d))
    S = np.eye(n) + np.triu(rng.uniform(-3, 3, (n, n)), 1)
    As = []
    for _ in range(n_vertices):
        N = coupling * rng.uniform(-1, 1, (n, n)) * scale
        np.fill_diagonal(N, 0.0)
        As.append(S @ (-np.diag(d) + N) @ np.linalg.inv(S))
    return As, S


def test_stiff_polytope_certified_with_lyapunov_rescaling():
    As, S = stiff_polytope()
    qs = quadratic_stability(None, As)                      # default scaling="lyapunov"
    c = qs.certificate
    assert qs.info["scaling"] == "lyapunov" and qs.covers_polytope and c["bound_ok"]
    assert qs.margin > 0 and c["scaled_vertex_max_eig"] + c["scaled_rounding_bound"] < 0
    assert c["scaled_rounding_bound"] < 1e-9 * abs(c["scaled_vertex_max_eig"]) + 1e-12
    assert qs.info["reference_condition"] > 1e6             # the reference Lyapunov solution spans the decades
    # independent check in coordinates where the known certificate S S^T is the identity
    Si = np.linalg.inv(S)
    for A in As:
        F = Si @ lyapunov_derivative(A, np.eye(4), qs.Q) @ Si.T
        G = Si @ qs.Q @ Si.T
        # relative to the sizes of the two terms: negative definite, Q > 0
        assert np.linalg.eigvalsh(F / np.linalg.norm(F, 2)).max() < 0
        assert np.linalg.eigvalsh(G).min() > 0


def test_stiff_polytope_with_parameter_dependent_E_pairwise():
    As, _ = stiff_polytope(n_vertices=3, seed=1)
    Es = [np.eye(4) * s for s in (1.0, 1.5, 2.0)]           # E_i = s_i I: E^-1 A stays quadratically stable
    qs = quadratic_stability(Es, As)
    assert qs.relaxation == "pairwise" and qs.certificate["bound_ok"]
    assert qs.certificate["sampled_stable"]


def test_unstable_average_is_rejected_and_options_are_checked():
    A1 = np.array([[-1.0, 10.0], [0.0, -1.0]])
    with pytest.raises(InfeasibleError):
        quadratic_stability(None, [A1, A1.T])
    with pytest.raises(ConfigError, match="scaling"):
        quadratic_stability(None, [A1], scaling="schur")
    # booleans keep their old meaning (True: diagonal balancing, False: none)
    assert quadratic_stability(None, [-np.eye(2)], scaling=True).info["scaling"] == "balance"
    assert quadratic_stability(None, [-np.eye(2)], scaling=False).info["scaling"] == "none"
