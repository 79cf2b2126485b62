"""H-infinity synthesis by LMIs (section 3.5.3) of a cached augmented plant; writes the verified controller.

For every design with ``designs/<design>/method: hinf_lmi``; the kernel's options
are ``designs/<design>/synthesis``.
"""
import logging

from lmicontrol.controllers import LTI
from lmicontrol.io import read_statespace, write_controller, write_json
from lmicontrol.pipeline import setup_script
from lmicontrol.synthesis.hinf_lmi import HinfLmiOptions, hinfsyn_lmi

config = setup_script(snakemake)
design = snakemake.wildcards.design
log = logging.getLogger("lmicontrol.hinf_synthesis")
plant, meta = read_statespace(snakemake.input.plant)
result = hinfsyn_lmi(plant, nmeas=meta["n_y"], ncon=meta["n_u"],
                     options=HinfLmiOptions.from_config(config["designs"][design]["synthesis"]))
verification = result.info.get("verification", {})
log.info("gamma %.6g (LMI %.6g), order %d, verified norm %.6g", result.gamma, result.gamma_lmi,
         result.order, result.verified_norm)
controller = LTI(result.controller, metadata={
    "feedback": "u = K y (positive feedback); controller inputs are the plant's measurements y",
    "gamma": result.gamma, "design": design, "n_y": meta["n_y"], "n_u": meta["n_u"]})
write_controller(snakemake.output.controller, controller, mat_path=snakemake.output.mat)
write_json(snakemake.output.metrics, {
    "gamma": result.gamma,
    "gamma_lmi": result.gamma_lmi,
    "order": result.order,
    "verified_norm": result.verified_norm,
    "closed_loop_spectral_abscissa": verification.get("spectral_abscissa"),
    "peak_frequency_rad_s": verification.get("peak_frequency"),
    "plant_states": int(plant.nstates),
})
