"""Gather per-run metrics files into one JSON keyed by run name."""
from lmicontrol.pipeline import setup_script
from lmicontrol.files import read_json, write_json

setup_script(snakemake)
write_json(snakemake.output[0], {run: read_json(path) for run, path in zip(snakemake.params.runs, snakemake.input.runs)})
