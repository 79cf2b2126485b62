"""One point of the gamma(theta) sweep of Figure 6.7: synthesize at one angle, record gamma."""
from lmicontrol.pipeline import setup_script
from lmicontrol.case_studies import rtac_hinf_problem
from lmicontrol.synthesis.hinf_lmi import HinfLmiOptions, hinfsyn_lmi
from lmicontrol.io import write_json

config = setup_script(snakemake)
theta_deg = float(snakemake.wildcards.theta)
_, plant, sizes = rtac_hinf_problem(config, theta_deg)
result = hinfsyn_lmi(plant, nmeas=sizes["n_y"], ncon=sizes["n_u"],
                     options=HinfLmiOptions.from_config(config["designs"]["rtac_hinf"].get("synthesis", {})))
write_json(snakemake.output[0], {"theta_deg": theta_deg, "gamma": result.gamma, "gamma_lmi": result.gamma_lmi,
                                 "order": result.order, "verified_norm": result.verified_norm})
