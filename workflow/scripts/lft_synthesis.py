"""LFT gain-scheduled synthesis (section 4.3) of a cached LFT plant; writes the verified controller.

For every design with ``designs/<design>/method: lft``; the kernel's options are
``designs/<design>/synthesis``, the seed of the frozen-point check ``numerics/random_seed``.
"""
import logging

from lmicontrol.controllers import LFTScheduled, box_from_metadata, box_metadata
from lmicontrol.io import read_statespace, write_controller, write_json
from lmicontrol.pipeline import setup_script
from lmicontrol.synthesis.lft_gain_scheduling import LFTSynthesisOptions, lft_gain_scheduled_hinf

config = setup_script(snakemake)
design = snakemake.wildcards.design
log = logging.getLogger("lmicontrol.lft_synthesis")
plant, meta = read_statespace(snakemake.input.plant)
spec = config["designs"][design]["synthesis"]
options = LFTSynthesisOptions.from_config(spec)
if "seed" not in spec.get("verify", {}):
    options = options.with_verify(seed=config["numerics"]["random_seed"])
result = lft_gain_scheduled_hinf(plant, meta["block_sizes"], meta["nmeas"], meta["ncon"], options=options)
log.info("gamma %.6g (LMI %.6g), order %d, frozen worst norm %.6g over %d points", result.gamma,
         result.gamma_lmi, result.order, result.frozen_worst_norm, result.frozen_points)
box = box_from_metadata(meta)
controller = LFTScheduled(result.controller, list(result.block_sizes), box, metadata=dict(
    feedback=("u = F_l(K, Theta) y (positive feedback); K inputs [y, theta-channel], outputs [u, theta-channel]; "
              "Theta = blockdiag(theta_i I_ri), theta normalized to [-1, 1]"),
    gamma=result.gamma, block_sizes=result.block_sizes, r=int(sum(result.block_sizes)), nmeas=meta["nmeas"],
    ncon=meta["ncon"], theta_normalization="theta_i = (p_i - centre_i) / half_width_i, |theta_i| <= 1",
    **box_metadata(box)))
write_controller(snakemake.output.controller, controller, mat_path=snakemake.output.mat)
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
