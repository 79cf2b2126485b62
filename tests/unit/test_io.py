"""Atomic, deterministic writers."""
import hashlib

import numpy as np
import pytest
import control

from lmicontrol.io import atomic_path, write_json, write_mat, write_statespace, read_statespace


def test_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "results" / "x.json"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert not target.exists()
    assert list(target.parent.iterdir()) == []


def test_json_and_mat_are_byte_deterministic(tmp_path):
    digests = []
    for i in range(2):
        write_json(tmp_path / f"a{i}.json", {"b": np.float64(1.5), "a": [np.int64(2)]})
        write_mat(tmp_path / f"k{i}.mat", {"A": np.eye(2)})
        digests.append([hashlib.sha256((tmp_path / f"{n}{i}.{e}").read_bytes()).hexdigest()
                        for n, e in (("a", "json"), ("k", "mat"))])
    assert digests[0] == digests[1]
    assert (tmp_path / "a0.json").read_text() == '{\n  "a": [\n    2\n  ],\n  "b": 1.5\n}\n'


def test_statespace_round_trip(tmp_path):
    sys = control.ss([[-1.0, 2.0], [0.0, -3.0]], [[1.0], [0.5]], [[1.0, 0.0]], [[0.1]])
    write_statespace(tmp_path / "p.npz", sys, note="x", n_y=1)
    back, meta = read_statespace(tmp_path / "p.npz")
    np.testing.assert_array_equal(back.A, sys.A)
    np.testing.assert_array_equal(back.D, sys.D)
    assert meta["note"] == "x" and meta["n_y"] == 1


def _lft_controller():
    from lmicontrol.controllers import LFTScheduled
    from lmicontrol.lft import ParameterBox
    rng = np.random.default_rng(1)
    # K with inputs [y (2), theta-channel (3)], outputs [u (1), theta-channel (3)], blocks [2, 1]
    K = control.ss(-np.eye(3) + 0.1 * rng.standard_normal((3, 3)), rng.standard_normal((3, 5)),
                   rng.standard_normal((4, 3)), 0.1 * rng.standard_normal((4, 5)))
    box = ParameterBox(("p1", "p2"), (0.1, -20.0), (1.0, 20.0))
    return LFTScheduled(K, [2, 1], box, metadata={"gamma": 6.5, "feedback": "u = F_l(K, Theta) y",
                                                  "block_sizes": [2, 1], "r": 3, "nmeas": 2, "ncon": 1,
                                                  "parameter_names": ["p1", "p2"], "parameter_lower": [0.1, -20.0],
                                                  "parameter_upper": [1.0, 20.0]})


def test_typed_controllers_round_trip(tmp_path):
    """Each kind reads back as itself; frozen(p) agrees with the LFT / interpolation formulas; .mat written."""
    from scipy.io import loadmat
    from lmicontrol.controllers import LTI, Polytopic
    from lmicontrol.io import read_controller, write_controller
    from lmicontrol.lft import ParameterBox, lower_lft, theta_matrix

    lti = LTI(control.ss([[-1.0]], [[1.0, 2.0]], [[3.0]], [[0.0, 0.5]]),
              metadata={"gamma": 0.9, "feedback": "u = K y", "n_y": 2, "n_u": 1})
    write_controller(tmp_path / "k.npz", lti, mat_path=tmp_path / "k.mat")
    back = read_controller(tmp_path / "k.npz")
    assert back.kind == "lti" and back.metadata["n_y"] == 2
    np.testing.assert_array_equal(back.frozen(None).B, lti.system.B)
    mat = loadmat(tmp_path / "k.mat")
    assert set(mat) >= {"A", "B", "C", "D", "gamma", "feedback"} and mat["gamma"].item() == 0.9

    lft = _lft_controller()
    write_controller(tmp_path / "lft.npz", lft)
    back = read_controller(tmp_path / "lft.npz")
    assert back.kind == "lft" and back.block_sizes == [2, 1] and back.box == lft.box and back.r == 3
    p = np.array([0.55, 10.0])                                   # theta = (0, 0.5)
    ref = lower_lft(lft.system, theta_matrix([0.0, 0.5], [2, 1]), 3)
    for got, want in zip(control.ssdata(back.frozen(p)), control.ssdata(ref)):
        np.testing.assert_allclose(got, want, atol=1e-14)
    np.testing.assert_allclose(back.matrices(p)[3], ref.D, atol=1e-14)

    box = ParameterBox(("a", "b"), (-1.0, 0.0), (1.0, 4.0))
    rng = np.random.default_rng(2)
    A, B, C, D = (rng.standard_normal((4, 2, 2)), rng.standard_normal((4, 2, 1)), rng.standard_normal((4, 1, 2)),
                  rng.standard_normal((4, 1, 1)))
    poly = Polytopic(A, B, C, D, box, metadata={"gamma": 2.0, "feedback": "u = K(p) e", "parameter_names": ["a", "b"],
                                                "parameter_lower": [-1.0, 0.0], "parameter_upper": [1.0, 4.0]})
    write_controller(tmp_path / "poly.npz", poly, mat_path=tmp_path / "poly.mat")
    back = read_controller(tmp_path / "poly.npz")
    assert back.kind == "polytopic" and back.box == box
    np.testing.assert_allclose(back.frozen([1.0, 4.0]).A, A[3], atol=1e-14)          # last corner
    np.testing.assert_allclose(back.frozen([0.0, 2.0]).D, D.mean(axis=0), atol=1e-14)  # centre: mean of vertices
    np.testing.assert_array_equal(back.matrices([5.0, -1.0])[0], back.matrices([1.0, 0.0])[0])   # projected
    with np.load(tmp_path / "poly.npz") as data:                 # readable without the package
        assert data["A"].shape == (4, 2, 2) and data["corners"].tolist() == [[-1, 0], [-1, 4], [1, 0], [1, 4]]


def test_controller_kind_and_bad_files(tmp_path):
    from lmicontrol.errors import ConfigError
    from lmicontrol.io import controller_kind, read_controller, write_npz
    assert controller_kind({"A", "corners"}, {}) == "polytopic"
    assert controller_kind({"A"}, {"block_sizes": [1]}) == "lft"
    assert controller_kind({"A"}, {}) == "lti" and controller_kind({"A"}, {"kind": "lft"}) == "lft"
    write_npz(tmp_path / "x.npz", A=np.eye(2))
    with pytest.raises(ConfigError, match="not a controller file"):
        read_controller(tmp_path / "x.npz")
    write_npz(tmp_path / "y.npz", A=np.eye(1), B=np.eye(1), C=np.eye(1), D=np.eye(1),
              metadata=np.array('{"block_sizes": [1]}'))
    with pytest.raises(ConfigError, match="no parameter box"):
        read_controller(tmp_path / "y.npz")
