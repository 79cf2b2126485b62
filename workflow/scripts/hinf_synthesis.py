"""H-infinity synthesis by LMIs of a cached augmented plant; writes the verified controller."""
import logging

from lmicontrol.pipeline import setup_script
from lmicontrol.io import read_statespace, write_statespace, write_mat, write_json
from lmicontrol.synthesis.hinf_lmi import HinfLmiOptions, hinfsyn_lmi

setup_script(snakemake)
log = logging.getLogger("lmicontrol.hinf_synthesis")
plant, meta = read_statespace(snakemake.input.plant)
result = hinfsyn_lmi(plant, nmeas=meta["n_y"], ncon=meta["n_u"],
                     options=HinfLmiOptions.from_config(snakemake.params.options))
verification = result.info.get("verification", {})
log.info("gamma %.6g (LMI %.6g), order %d, verified norm %.6g", result.gamma, result.gamma_lmi,
         result.order, result.verified_norm)
convention = "u = K y (positive feedback); controller inputs are the plant's measurements y"
write_statespace(snakemake.output.controller, result.controller, feedback=convention,
                 gamma=result.gamma, design=snakemake.wildcards.design, n_y=meta["n_y"], n_u=meta["n_u"])
write_mat(snakemake.output.mat, {"A": result.controller.A, "B": result.controller.B,
                                 "C": result.controller.C, "D": result.controller.D,
                                 "gamma": result.gamma, "feedback": convention})
write_json(snakemake.output.metrics, {
    "gamma": result.gamma,
    "gamma_lmi": result.gamma_lmi,
    "order": result.order,
    "verified_norm": result.verified_norm,
    "closed_loop_spectral_abscissa": verification.get("spectral_abscissa"),
    "peak_frequency_rad_s": verification.get("peak_frequency"),
    "plant_states": int(plant.nstates),
})
