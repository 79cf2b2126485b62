"""Figures of merit and parameter trajectories."""
import numpy as np
import pytest
import control

from lmicontrol.analysis.responses import settling_time, step_response_traces, bandwidth_crossing
from lmicontrol.cases import missile
from lmicontrol.trajectories import damped_spiral, piecewise_linear
from lmicontrol.interconnect import disturbance_closed_loop
from lmicontrol.errors import ConfigError
from lmicontrol.pipeline import config_sections, sweep_values, figure_tag


def test_settling_time_of_first_order_step():
    t = np.linspace(0, 10, 100001)
    y = 1 - np.exp(-t)                       # 2 % band: t = ln 50 = 3.912
    assert settling_time(t, y, 1.0) == pytest.approx(np.log(50), abs=1e-3)
    assert np.isnan(settling_time(t[:20000], y[:20000], 1.0))     # not settled within 2 s
    # impulse-like response decaying to zero: band relative to the peak
    z = t * np.exp(-t)
    # t exp(-t) = 0.02 / e  at t = 6.834
    assert settling_time(t, z, 0.0) == pytest.approx(6.834, abs=2e-3)


def test_step_response_traces_match_analytic():
    t = np.linspace(0, 5, 501)
    y = step_response_traces(control.ss(control.tf([2.0], [1.0, 2.0])), [0.5], t)
    np.testing.assert_allclose(y[0], 0.5 * (1 - np.exp(-2 * t)), atol=1e-9)


def test_bandwidth_crossing():
    omega = np.logspace(-2, 2, 2001)
    gain = 1 / np.abs(1j * omega + 1) * 10      # crosses 1 at sqrt(99)
    assert bandwidth_crossing(omega, gain, 1.0) == pytest.approx(np.sqrt(99), rel=1e-3)


def test_missile_trajectory_1_section_7_3_2(config):
    trajectories = missile.trajectories(config["designs"]["missile_gs"])
    z, m = trajectories["trajectory_1"](np.array([0.0, 0.1]))
    np.testing.assert_allclose(z, [2.25 + 1.70, 2.25 + 1.70 * np.exp(-0.4) * np.cos(2.0)])
    np.testing.assert_allclose(m, [50.0, 50 + 49 * np.exp(-0.4) * np.sin(2.0)])
    # both trajectories stay inside the design box of section 7.2
    t = np.linspace(0, 2, 2001)
    for trajectory in trajectories.values():
        z, m = trajectory(t)
        assert z.min() >= 0.5 and z.max() <= 4.0 and m.min() >= 0.0 and m.max() <= 106.0


def test_piecewise_linear_rejects_unsorted_times():
    assert piecewise_linear(0.5, [0, 1], [0, 2]) == pytest.approx(1.0)
    with pytest.raises(ConfigError, match="strictly increasing"):
        piecewise_linear(0.5, [0, 1, 1], [0, 2, 3])
    assert damped_spiral(0.0, 1.0, 2.0, 1.0, 1.0, "sin") == pytest.approx(1.0)


def test_disturbance_closed_loop_positive_feedback():
    # scalar plant y = 1/(s+1) (d + u), static controller u = -2 y -> y = d / (s + 3)
    plant = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]])
    loop = disturbance_closed_loop(plant, control.ss([], [], [], [[-2.0]]), 1)
    np.testing.assert_allclose(loop(0.0), [[1 / 3], [-2 / 3]])
    np.testing.assert_allclose(np.linalg.eigvals(loop.A), [-3.0])


def test_pipeline_helpers():
    cfg = {"a": {"b": 1, "c": [1, 2]}, "d": 3}
    assert config_sections(cfg, "a/c", "d") == {"a/c": [1, 2], "d": 3}
    assert sweep_values(-1.0, 1.0, 3) == ["-001.000", "+000.000", "+001.000"]
    assert figure_tag("5.20") == "fig5_20" and figure_tag("B.1") == "figB_1"
