"""LFT augmented plant of the RTAC gain-scheduled design (section 6.4)."""
from lmicontrol.cases import rtac
from lmicontrol.io import write_plant
from lmicontrol.pipeline import setup_script

config = setup_script(snakemake)
write_plant(snakemake.output.plant, rtac.problem(config, "rtac_gs"))
