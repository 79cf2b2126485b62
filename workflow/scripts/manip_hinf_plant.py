"""Augmented plant of the mixed-sensitivity design of section 5.4.1 (linearized at q2 = 180 deg)."""
from lmicontrol.pipeline import setup_script
from lmicontrol.case_studies import manip_hinf_problem
from lmicontrol.io import write_statespace

config = setup_script(snakemake)
q2_deg = config["designs"]["manip_hinf"]["q2_deg"]
linear, plant, sizes = manip_hinf_problem(config)
write_statespace(snakemake.output.plant, plant, **sizes, q2_deg=q2_deg,
                 description="mixed sensitivity [W1 S; W2 KS; W3 T]: inputs [r, u], outputs [z1, z2, z3, y = r - q]")
write_statespace(snakemake.output.linear, linear, q2_deg=q2_deg)
