"""Gather every step's metrics into results/summary.json (checked by CI against references)."""
from lmicontrol.pipeline import setup_script
from lmicontrol.files import read_json, write_json

setup_script(snakemake)
sources = snakemake.params.sources
write_json(snakemake.output[0], {key: read_json(path) for key, path in sorted(sources.items())})
