"""LFT augmented plant of the missile autopilot (chapter 7, (7.3.1)-(7.3.3))."""
from lmicontrol.cases import missile
from lmicontrol.io import write_plant
from lmicontrol.pipeline import setup_script

config = setup_script(snakemake)
write_plant(snakemake.output.plant, missile.problem(config, "missile_gs"))
