"""Glue between Snakemake scripts and the library: set-up, figure registry, summary."""
from __future__ import annotations

from pathlib import Path

from .reproducibility import pin_threads
from .config import load_yaml


def setup_script(snakemake) -> dict:
    """Call first in every workflow script: pins BLAS threads, logs to the rule's log file,
    and returns the (already validated) config."""
    import logging
    config = snakemake.config
    pin_threads(int(config["numerics"]["blas_threads"]))
    if len(snakemake.log):
        Path(snakemake.log[0]).parent.mkdir(parents=True, exist_ok=True)
        logging.basicConfig(filename=snakemake.log[0], filemode="w", level=logging.INFO,
                            format="%(levelname)s %(name)s: %(message)s", force=True)
    logging.getLogger("lmicontrol").info("rule %s", getattr(snakemake, "rule", "?"))
    return config


def load_figure_registry(path) -> dict:
    """The thesis's figure list (``config/figures.yaml``): ``{tag: {number, kind, status, caption}}``."""
    return load_yaml(path)["figures"]


def figure_tag(number: str) -> str:
    """``'5.20' -> 'fig5_20'``, ``'B.1' -> 'figB_1'``."""
    return "fig" + number.replace(".", "_")


def figure_outputs(tag: str, formats=("pdf", "png")) -> list[str]:
    return [str(Path("figures") / f"{tag}.{fmt}") for fmt in formats]


def config_sections(config: dict, *paths: str) -> dict:
    """The config sections (``"a/b/c"`` paths) a rule depends on.

    Passed as the rule's ``params`` so that Snakemake re-runs the rule when one
    of them changes (its ``params`` rerun trigger); scripts read them back from
    ``snakemake.config``.
    """
    out = {}
    for path in paths:
        node = config
        for key in path.split("/"):
            node = node[key]
        out[path] = node
    return out


def sweep_values(minimum: float, maximum: float, points: int) -> list[str]:
    """Evenly spaced sweep values formatted for file names (``+045.000``), a scatter-gather key."""
    import numpy as np
    return [f"{a:+08.3f}" for a in np.linspace(minimum, maximum, points)]
