"""The two H-infinity norm computations against analytic values."""
import numpy as np
import pytest
import control

from lmicontrol.analysis.norms import hinf_norm, hinf_norm_hamiltonian, is_stable


def test_second_order_resonance_peak():
    zeta = 0.1
    sys = control.ss(control.tf([1.0], [1.0, 2 * zeta, 1.0]))
    exact = 1 / (2 * zeta * np.sqrt(1 - zeta ** 2))
    assert hinf_norm(sys)[0] == pytest.approx(exact, rel=1e-8)
    assert hinf_norm(sys)[1] == pytest.approx(np.sqrt(1 - 2 * zeta ** 2), rel=1e-6)
    assert hinf_norm_hamiltonian(sys) == pytest.approx(exact, rel=1e-5)


def test_stiff_system_does_not_hang():
    # poles from -7e-3 to -1e7, as in the manipulator loop with W2
    sys = control.ss(control.tf([1.0], [1.0, 0.007])) + control.ss(control.tf([1e7], [1.0, 1e7]))
    assert hinf_norm_hamiltonian(sys) == pytest.approx(hinf_norm(sys)[0], rel=1e-4)


def test_unstable_system_is_refused():
    with pytest.raises(ValueError, match="not stable"):
        hinf_norm(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]]))
    assert not is_stable(np.array([[0.0]]))
