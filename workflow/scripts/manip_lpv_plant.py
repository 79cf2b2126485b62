"""Descriptor LPV generalized plant of the gain-scheduled manipulator design (section 5.4.3)."""
from lmicontrol.io import write_affine_system
from lmicontrol.pipeline import setup_script
from lmicontrol.case_studies import manip_lpv_problem

config = setup_script(snakemake)
system, nmeas, ncon = manip_lpv_problem(config)
write_affine_system(snakemake.output.plant, system, nmeas=nmeas, ncon=ncon,
                    model="(5.4.17)-(5.4.20) with the mixed-sensitivity weights W1, W2 (Figure 5.23); "
                          "inputs [r, u], outputs [W1 e, W2 u, e]")
