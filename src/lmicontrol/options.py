"""Options dataclasses from configuration mappings.

Every kernel takes its options as one dataclass (e.g.
:class:`~lmicontrol.synthesis.hinf_lmi.HinfLmiOptions`) whose shared parts are
themselves dataclasses (``solver``: :class:`~lmicontrol.lmi.SolverPolicy`,
``verify``: :class:`~lmicontrol.analysis.verify.VerifyOptions`).
:func:`options_from_mapping` builds such an object from a plain mapping (a
config section), checking every key.
"""
from __future__ import annotations

from dataclasses import fields, is_dataclass, replace
from typing import Mapping

from .errors import ConfigError

__all__ = ["options_from_mapping", "KernelOptionsMixin"]


def options_from_mapping(cls, spec: Mapping | None, who: str | None = None):
    """``cls(**spec)`` with nested dataclass fields built from nested mappings.

    Keys not given keep ``cls``'s defaults; a nested mapping updates the
    default of its field (a dataclass with a ``from_config(spec, default)``
    classmethod builds itself, e.g. a solver name for a ``SolverPolicy``);
    lists become tuples where the default is a tuple.

    Raises
    ------
    ConfigError
        Unknown keys (the message lists the valid ones) or values the
        dataclass rejects.
    """
    who = who or cls.__name__
    spec = dict(spec or {})
    valid = [f.name for f in fields(cls)]
    unknown = sorted(set(spec) - set(valid))
    if unknown:
        raise ConfigError(f"{who}: unknown option(s) {unknown}; valid options: {', '.join(valid)}")
    base = cls()
    kw = {}
    try:
        for key, value in spec.items():
            default = getattr(base, key)
            if is_dataclass(default) and hasattr(type(default), "from_config"):
                kw[key] = type(default).from_config(value, default)
            elif is_dataclass(default):
                if not isinstance(value, Mapping):
                    raise ConfigError(f"{who}: option {key!r} must be a mapping of "
                                      f"{', '.join(f.name for f in fields(default))}")
                inner_valid = {f.name for f in fields(default)}
                bad = sorted(set(value) - inner_valid)
                if bad:
                    raise ConfigError(f"{who}: unknown key(s) {bad} in {key!r}; valid: {', '.join(sorted(inner_valid))}")
                kw[key] = replace(default, **value)
            elif isinstance(default, tuple) and isinstance(value, (list, tuple)):
                kw[key] = tuple(value)
            else:
                kw[key] = value
        return cls(**kw)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{who}: {exc}") from exc


class KernelOptionsMixin:
    """``with_verify`` / ``with_solver``: a copy with some fields of the ``verify`` or ``solver`` part changed."""

    def with_verify(self, **changes):
        return replace(self, verify=replace(self.verify, **changes))

    def with_solver(self, **changes):
        return replace(self, solver=replace(self.solver, **changes))
