"""LFT gain-scheduled synthesis (section 4.3) of a cached LFT plant; writes the verified controller."""
import logging
from dataclasses import replace

from lmicontrol.pipeline import setup_script
from lmicontrol.io import read_statespace, write_statespace, write_mat, write_json
from lmicontrol.synthesis.lft_gain_scheduling import LFTSynthesisOptions, lft_gain_scheduled_hinf

setup_script(snakemake)
log = logging.getLogger("lmicontrol.lft_synthesis")
plant, meta = read_statespace(snakemake.input.plant)
options = LFTSynthesisOptions.from_config(snakemake.params.options)
if "seed" not in snakemake.params.options.get("verify", {}):
    options = replace(options, verify=replace(options.verify, seed=snakemake.params.seed))
result = lft_gain_scheduled_hinf(plant, meta["block_sizes"], meta["nmeas"], meta["ncon"], options=options)
log.info("gamma %.6g (LMI %.6g), order %d, frozen worst norm %.6g over %d points", result.gamma,
         result.gamma_lmi, result.order, result.frozen_worst_norm, result.frozen_points)
convention = ("u = F_l(K, Theta) y (positive feedback); K inputs [y, theta-channel], "
              "outputs [u, theta-channel]; Theta = blockdiag(theta_i I_ri), theta normalized to [-1, 1]")
box = {key: meta[key] for key in ("parameter_names", "parameter_lower", "parameter_upper")}
write_statespace(snakemake.output.controller, result.controller, feedback=convention, gamma=result.gamma,
                 block_sizes=result.block_sizes, r=int(sum(result.block_sizes)), nmeas=meta["nmeas"],
                 ncon=meta["ncon"], theta_normalization="theta_i = (p_i - centre_i) / half_width_i, |theta_i| <= 1",
                 **box)
write_mat(snakemake.output.mat, {"A": result.controller.A, "B": result.controller.B, "C": result.controller.C,
                                 "D": result.controller.D, "gamma": result.gamma,
                                 "block_sizes": result.block_sizes, "r": int(sum(result.block_sizes)),
                                 "feedback": convention,
                                 "parameter_lower": meta["parameter_lower"],
                                 "parameter_upper": meta["parameter_upper"]})
write_json(snakemake.output.metrics, {
    "gamma": result.gamma,
    "gamma_lmi": result.gamma_lmi,
    "order": result.order,
    "block_sizes": result.block_sizes,
    "frozen_worst_norm": result.frozen_worst_norm,
    "frozen_points": result.frozen_points,
    "plant_states": int(plant.nstates),
    # the gamma-ladder attempts, if a ladder was configured (no timings: results must be deterministic)
    "gamma_ladder": [{"factor": a["factor"], "gamma": a["gamma"], "outcome": a["outcome"]}
                     for a in result.info.get("gamma_ladder", [])],
    "gamma_ladder_factor": result.info.get("gamma_ladder_factor"),
})
