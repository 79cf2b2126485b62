"""One point of the gamma(theta) sweep of Figure 6.7: synthesize at one angle, record gamma."""
from lmicontrol.cases import rtac
from lmicontrol.files import write_json
from lmicontrol.pipeline import setup_script
from lmicontrol.synthesis.hinf_lmi import HinfLmiOptions, hinfsyn_lmi

config = setup_script(snakemake)
theta_deg = float(snakemake.wildcards.theta)
problem = rtac.hinf_problem(config, theta_deg)
result = hinfsyn_lmi(problem.plant, nmeas=problem.nmeas, ncon=problem.ncon,
                     options=HinfLmiOptions.from_config(problem.options))
write_json(snakemake.output[0], {"theta_deg": theta_deg, "gamma": result.gamma, "gamma_lmi": result.gamma_lmi,
                                 "order": result.order, "verified_norm": result.verified_norm})
