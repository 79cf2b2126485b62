"""Loading and validating ``config/config.yaml``.

Structural checks use the JSON schema ``config/schema.yaml`` (the same one that
the Snakefile passes to ``snakemake.utils.validate``); :func:`check_config`
adds the semantic checks a schema cannot express.  Every failure raises
:class:`~lmicontrol.errors.ConfigError` naming the offending key.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml
import jsonschema

from .errors import ConfigError
from .weights import weight_from_spec


def load_yaml(path) -> dict:
    with open(path, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def validate_schema(config: dict, schema_path) -> None:
    """Validate ``config`` against the JSON schema in ``schema_path``."""
    schema = load_yaml(schema_path)
    try:
        jsonschema.validate(config, schema)
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path) or "<root>"
        raise ConfigError(f"config.yaml: invalid value at '{where}': {exc.message}") from None


def _check_interval(key: str, interval) -> None:
    lo, hi = interval
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise ConfigError(f"config.yaml: bounds '{key}' = {interval} must be finite")
    if not lo < hi:
        raise ConfigError(
            f"config.yaml: bounds '{key}' = {interval} are inverted or empty; write [lower, upper] with lower < upper")


def check_config(config: dict) -> dict:
    """Semantic checks: ordered parameter bounds, stable minimum-phase weights, epsilon consistent.

    Returns the config unchanged, so it can be chained.
    """
    for name, interval in config["manipulator"]["lpv"]["parameter_bounds"].items():
        _check_interval(f"manipulator/lpv/parameter_bounds/{name}", interval)
    for name, interval in config["rtac"]["gs_parameter_bounds"].items():
        _check_interval(f"rtac/gs_parameter_bounds/{name}", interval)
    for name, interval in config["missile"]["parameter_bounds"].items():
        _check_interval(f"missile/parameter_bounds/{name}", interval)
    _check_interval("rtac/open_loop_sigma/omega_range", config["rtac"]["open_loop_sigma"]["omega_range"])
    if config["rtac"]["open_loop_sigma"]["omega_range"][0] <= 0:
        raise ConfigError("config.yaml: rtac/open_loop_sigma/omega_range must be positive (log axis)")
    for design, spec in config["designs"].items():
        for wname, wspec in spec.get("weights", {}).items():
            try:
                weight_from_spec(wspec, wname)
            except ConfigError as exc:
                raise ConfigError(f"config.yaml: designs/{design}/weights/{wname}: {exc}") from None
    # epsilon of Table 6.1 is derived from the other parameters; a mismatch signals a typo.
    from .models.rtac import RTACParameters
    rtac = RTACParameters.from_config(config["rtac"]["parameters"])
    if abs(rtac.coupling - rtac.epsilon) > 5e-3:
        raise ConfigError(
            f"config.yaml: rtac/parameters/epsilon = {rtac.epsilon} disagrees with "
            f"m e / sqrt((I + m e^2)(M + m)) = {rtac.coupling:.4f} (Table 6.1); check M, m, e, I")
    return config


def load_config(path="config/config.yaml", schema_path=None) -> dict:
    """Load, schema-validate and semantically check a configuration file."""
    path = Path(path)
    schema_path = Path(schema_path) if schema_path else path.with_name("schema.yaml")
    config = load_yaml(path)
    validate_schema(config, schema_path)
    return check_config(config)
