"""The cheaper mu / mixed-mu evaluations give the same bits as the straightforward ones.

The pipeline's mu jobs are required to produce byte-identical results after the
speed-ups of issue 12 (benchmarks/mixed_mu_results.md, "Job cost of the mu
analyses"), so these tests compare with ``==``, not with a tolerance: the
numpy properties the speed-ups rely on (stacked eigenvalues, the fast path of
``np.linalg.norm``), a per-iterate reference of the power iteration, and that
no fast upper bound or power-iteration start is computed twice for one matrix.
"""
import numpy as np
import pytest
import control

import lmicontrol.analysis.mixed_mu as mixed_mu_module
import lmicontrol.analysis.mu as mu_module
from lmicontrol.analysis.mu import Block, BlockStructure, frequency_response_matrices, mu_lower_bound, worst_case_gain
from lmicontrol.analysis.mixed_mu import mixed_mu_bounds


def cmat(rng, n, m):
    return rng.standard_normal((n, m)) + 1j * rng.standard_normal((n, m))


def same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("n", [4, 6, 10])
def test_stacked_eigvals_equal_per_matrix_calls(n):
    """mu_lower_bound computes the eigenvalues of all iterates of a start in one stacked call."""
    rng = np.random.default_rng(n)
    stack = np.array([cmat(rng, n, n) for _ in range(50)])
    stacked = np.linalg.eigvals(stack)
    assert all(same_bits(stacked[k], np.linalg.eigvals(stack[k])) for k in range(len(stack)))


def test_norm_fast_path_is_the_dot_formula():
    """mixed_mu's vector norm replicates np.linalg.norm's own arithmetic for complex vectors."""
    rng = np.random.default_rng(1)
    for n in (1, 2, 3, 4, 7):
        for _ in range(20):
            x = cmat(rng, n, 1).ravel()
            assert same_bits(np.linalg.norm(x), np.sqrt(x.real.dot(x.real) + x.imag.dot(x.imag)))


def reference_power_iteration(M, bs, starts, max_iter=300, tol=1e-10):
    """The power iteration of mu_lower_bound with one eigenvalue call per iterate (Packard, Fan & Doyle)."""
    def align(a, w):
        D = np.zeros((bs.n_w, bs.n_z), complex)
        for i, b in enumerate(bs.blocks):
            zs, ws = bs.z_slice(i), bs.w_slice(i)
            ai, wi = a[zs], w[ws]
            if b.kind == "full":
                na, nw = np.sqrt(np.vdot(ai, ai).real), np.sqrt(np.vdot(wi, wi).real)
                if na > 0 and nw > 0:
                    D[ws, zs] = np.outer(wi / (na * nw), ai.conj())
            else:
                c = np.vdot(ai, wi)
                D[ws, zs] = (c / abs(c) if abs(c) > 0 else 1.0) * np.eye(b.n_w)
        return D

    best = (0.0, None, None)
    for b, w in starts:
        b, w = np.asarray(b, complex), np.asarray(w, complex)
        beta_old = -1.0
        for _ in range(max_iter):
            a = M @ b
            na = np.sqrt(np.vdot(a, a).real)
            a /= na
            w = M.conj().T @ (align(a, w).conj().T @ w)
            w /= np.sqrt(np.vdot(w, w).real)
            Delta = align(a, w)
            b = Delta @ a
            lam = np.linalg.eigvals(M @ Delta)
            i = int(np.argmax(np.abs(lam)))
            if float(abs(lam[i])) > best[0]:
                best = (float(abs(lam[i])), Delta, lam[i])
            if abs(na - beta_old) <= tol * max(na, 1e-300):
                break
            beta_old = na
            b /= np.sqrt(np.vdot(b, b).real)
    return best[0], best[1] / best[2]


def test_power_iteration_matches_per_iterate_reference():
    bs = BlockStructure([Block("repeated", 2, 2), Block("full", 2, 3), Block("full", 1, 1)])
    rng = np.random.default_rng(7)
    for _ in range(3):
        M = cmat(rng, bs.n_z, bs.n_w)
        starts = [(cmat(rng, bs.n_w, 1).ravel(), cmat(rng, bs.n_w, 1).ravel()) for _ in range(3)]
        lower, Delta, info = mu_lower_bound(M, bs, starts=starts, n_random=0)
        ref_lower, ref_Delta = reference_power_iteration(M, bs, starts)
        assert lower > 0 and info["starts"] == 3
        assert lower == ref_lower
        assert same_bits(Delta, ref_Delta)


def test_worst_case_fallback_does_not_repeat_the_fast_bound(monkeypatch):
    """Near 1 (and always for repeated blocks) worst_case_gain's level test falls back to mu_bounds,
    which starts with the fast upper bound the test has just computed: it is not computed again."""
    calls = []
    original = mu_module.mu_upper_bound

    def counting(M, blocks, **kw):
        logd0 = kw.get("logd0")
        calls.append((np.asarray(M).tobytes(), None if logd0 is None else np.asarray(logd0).tobytes(),
                      kw.get("lmi")))
        return original(M, blocks, **kw)

    monkeypatch.setattr(mu_module, "mu_upper_bound", counting)
    rng = np.random.default_rng(4)
    A = rng.standard_normal((4, 4))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(4)
    N = control.ss(A, rng.standard_normal((4, 3)), rng.standard_normal((3, 4)), 0.3 * rng.standard_normal((3, 3)))
    unc = BlockStructure([Block("repeated", 2, 2)])
    omega = np.logspace(-1, 1, 4)
    rs_bound = max(np.linalg.norm(M[:2, :2], 2) for M in frequency_response_matrices(N, omega))
    wc = worst_case_gain(N, unc, 0.5 / rs_bound, omega, lmi=False)
    assert np.isfinite(wc.upper) and wc.upper >= wc.lower > 0
    fast = [c for c in calls if c[2] is False]
    assert len(fast) > 10
    assert all(fast[k] != fast[k + 1] for k in range(len(fast) - 1))


def test_mixed_bounds_run_the_power_start_once(monkeypatch):
    """mixed_mu_bounds's gap-refining pass re-uses the complex power-iteration start of its first pass."""
    count = []
    original = mixed_mu_module.mu_lower_bound

    def counting(M, blocks, **kw):
        count.append(1)
        return original(M, blocks, **kw)

    monkeypatch.setattr(mixed_mu_module, "mu_lower_bound", counting)
    bs = BlockStructure([Block("repeated", 2, 2, real=True), Block("full", 2, 2)])
    M = cmat(np.random.default_rng(3), 4, 4)
    r = mixed_mu_bounds(M, bs)
    assert r.info["lower_starts"] > 3                 # the refining pass ran (vertex and random starts)
    assert len(count) == 1
    assert 0 < r.lower <= r.upper * (1 + 1e-9)
