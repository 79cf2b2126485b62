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
