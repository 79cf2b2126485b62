"""Polytopic gain-scheduled H-infinity synthesis (section 4.2, hinfgs) of a cached descriptor LPV plant.

For every design with ``designs/<design>/method: polytopic``.  The vertex
controllers are written only after the kernel's verification: at the vertices
and at seeded random frozen points of the box (``numerics/random_seed``), the
frozen closed loop on the true descriptor plant is stable with norm <= gamma.
"""
import logging

import numpy as np

from lmicontrol.controllers import Polytopic, box_metadata
from lmicontrol.io import read_affine_system, write_controller, write_json
from lmicontrol.pipeline import setup_script
from lmicontrol.synthesis.polytopic import PolytopicOptions, descriptor_to_polytopic, polytopic_hinf

config = setup_script(snakemake)
design = snakemake.wildcards.design
log = logging.getLogger("lmicontrol.polytopic_synthesis")
system, meta = read_affine_system(snakemake.input.plant)
plant, cover = descriptor_to_polytopic(system, meta["nmeas"], meta["ncon"])
spec = config["designs"][design]["synthesis"]
options = PolytopicOptions.from_config(spec)
if "seed" not in spec.get("verify", {}):
    options = options.with_verify(seed=config["numerics"]["random_seed"])
result = polytopic_hinf(plant, frozen_plant=cover.frozen_plant, options=options)
log.info("gamma %.6g (LMI %.6g), order %d, worst verified norm %.6g over %d points", result.gamma,
         result.gamma_lmi, result.order, result.max_verified_norm, len(result.verification))
Ks = result.vertex_controllers
stack = {key: np.stack([np.asarray(getattr(K, key), float) for K in Ks]) for key in "ABCD"}
convention = ("u = K(p) e (positive feedback on e = r - q), K(p) = sum_i alpha_i(p) K_i with the multilinear "
              "coordinates alpha_i of p in the box; vertex i at corner i (first parameter slowest)")
controller = Polytopic(**stack, box=system.box,
                       metadata=dict(box_metadata(system.box), feedback=convention, gamma=float(result.gamma)))
write_controller(snakemake.output.controller, controller, mat_path=snakemake.output.mat)
write_json(snakemake.output.metrics, {
    "gamma": result.gamma,
    "gamma_lmi": result.gamma_lmi,
    "order": result.order,
    "vertices": len(Ks),
    "verified_points": len(result.verification),
    "frozen_worst_norm": result.max_verified_norm,
    "plant_states": int(system.n_states),
    # the vertex cover of the descriptor model (docs/assumptions.md 33)
    "E_invertible_proof": bool(cover.E_invertible_proof),
    "cover_error": float(cover.cover_error),
})
