"""Seeded random test plants shared by the kernel tests (not a test module)."""
import numpy as np
import control


def regular_plant(seed):
    """Stable random plant with D12 = [1; 0], D21 = [0, 1] (Riccati applicable).

    4 states, inputs [w (2), u (1)], outputs [z (2), y (1)].
    """
    rng = np.random.default_rng(seed)
    n, m1, m2, p1, p2 = 4, 2, 1, 2, 1
    A = rng.standard_normal((n, n))
    A = A - (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)
    B = rng.standard_normal((n, m1 + m2))
    C = rng.standard_normal((p1 + p2, n))
    D = np.zeros((p1 + p2, m1 + m2))
    D[:p1, m1:] = [[1.0], [0.0]]
    D[p1:, :m1] = [[0.0, 1.0]]
    return control.ss(A, B, C, D)
