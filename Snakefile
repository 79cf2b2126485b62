# Reproduction pipeline of "Robust and gain-scheduled control using linear matrix inequalities".
#   snakemake -j2            everything implemented so far
#   snakemake -j2 fig6_2     one figure and only what it needs
# Rules live in workflow/rules (one file per chapter), scripts in workflow/scripts.
import os
import sys
from pathlib import Path

from snakemake.utils import min_version, validate

min_version("9.0")

sys.path.insert(0, str(Path(workflow.basedir) / "src"))
from lmicontrol.config import check_config  # noqa: E402
from functools import partial  # noqa: E402

from lmicontrol.pipeline import load_figure_registry, figure_outputs  # noqa: E402
from lmicontrol.pipeline import config_sections as _config_sections, sweep_values  # noqa: E402

configfile: "config/config.yaml"


validate(config, "config/schema.yaml")
check_config(config)

# Environment of every job: pinned BLAS threads (multithreaded reductions are not
# bitwise reproducible), fixed hash seed and timestamp epoch, and the library on
# the path even when it is not pip-installed.
_threads = str(config["numerics"]["blas_threads"])
_job_environment = {name: _threads for name in
                    ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS")}
_job_environment.update(PYTHONHASHSEED="0", SOURCE_DATE_EPOCH="0",
                        PYTHONPATH=os.pathsep.join(filter(None, [str(Path(workflow.basedir) / "src"),
                                                                 os.environ.get("PYTHONPATH")])))
os.environ.update(_job_environment)


# config_sections("a/b", ...): the config a rule depends on, as params (rerun trigger)
config_sections = partial(_config_sections, config)
FIGURES = load_figure_registry("config/figures.yaml")
IMPLEMENTED_FIGURES = [tag for tag, fig in FIGURES.items() if fig["status"] == "implemented"]
# Per-step metrics gathered into results/summary.json; each chapter's rules add to it.
SUMMARY_SOURCES = {}
TABLES = []


rule all:
    input:
        lambda wildcards: [f for tag in IMPLEMENTED_FIGURES for f in figure_outputs(tag)],
        lambda wildcards: TABLES,
        "results/summary.json",
        "results/reproduction_report.md",
        "results/environment.json",
    default_target: True


include: "workflow/rules/common.smk"
include: "workflow/rules/chapter5.smk"
include: "workflow/rules/chapter6.smk"
include: "workflow/rules/chapter7.smk"
include: "workflow/rules/appendixB.smk"
include: "workflow/rules/targets.smk"
