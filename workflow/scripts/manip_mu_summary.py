"""The summary entry of the mu design: the design metrics with the structure analyses merged in."""
from lmicontrol.files import read_json, write_json
from lmicontrol.pipeline import setup_script

setup_script(snakemake)
summary = read_json(snakemake.input.design)
summary.update(read_json(snakemake.input.structures))
write_json(snakemake.output[0], summary)
