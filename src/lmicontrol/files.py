"""Files on disk, written atomically and deterministically: nothing half-written is ever left in ``results/``.

Every writer writes to a temporary file in the destination folder and renames
it into place (``os.replace`` is atomic on POSIX), so a crash or an exception
leaves either the old file or no file.  JSON is sorted and indented, ``.npz``
uncompressed and ``.mat`` without the time stamp, so two runs give the same
bytes.  The typed objects (state-space systems, plants, controllers) are in
:mod:`lmicontrol.io`, built on these.
"""
from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["atomic_path", "to_jsonable", "write_json", "read_json", "read_yaml", "write_text", "write_npz",
           "write_mat"]


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None):
    """Yield a temporary path next to ``path``; rename it to ``path`` only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix or path.suffix, dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def to_jsonable(obj):
    """``obj`` with numpy scalars and arrays as Python numbers and lists, non-finite floats as None."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def write_json(path, data) -> None:
    """Write ``data`` as sorted, indented JSON (deterministic bytes)."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(to_jsonable(data), indent=2, sort_keys=True) + "\n", encoding="utf-8")


def read_json(path):
    return json.loads(Path(path).read_text(encoding="utf-8"))


def read_yaml(path):
    """A YAML file (``yaml.safe_load``), e.g. ``config/figures.yaml``."""
    import yaml
    with open(path, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def write_text(path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_npz(path, **arrays) -> None:
    """``numpy.savez`` (uncompressed, deterministic) to ``path`` atomically."""
    with atomic_path(path, suffix=".npz") as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)


def write_mat(path, data: dict) -> None:
    """MATLAB/Octave ``.mat`` file (scipy.io.savemat) written atomically."""
    from scipy.io import savemat
    with atomic_path(path, suffix=".mat") as tmp:
        savemat(tmp, data)
        # scipy stamps the 116-byte descriptive header with the current time;
        # overwrite it with a fixed text so that two runs give identical bytes.
        raw = bytearray(tmp.read_bytes())
        header = b"MATLAB 5.0 MAT-file, written by lmicontrol"
        raw[:116] = header.ljust(116, b" ")
        tmp.write_bytes(bytes(raw))
