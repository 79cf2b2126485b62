"""Write results/environment.json: Python, package versions, BLAS (provenance of every result)."""
from lmicontrol.pipeline import setup_script
from lmicontrol.provenance import environment_report
from lmicontrol.files import write_json

setup_script(snakemake)
write_json(snakemake.output[0], environment_report())
