"""Polytopic gain-scheduled H-infinity synthesis (section 4.2, hinfgs) of a cached descriptor LPV plant.

The vertex controllers are written only after the kernel's verification: at the
8 vertices and at seeded random frozen points of the box, the frozen closed
loop on the true descriptor plant is stable with norm <= gamma.
"""
import json
import logging
from dataclasses import replace

import numpy as np

from lmicontrol.io import read_affine_system, write_json, write_mat, write_npz
from lmicontrol.pipeline import setup_script
from lmicontrol.synthesis.polytopic import PolytopicOptions, box_corners, descriptor_to_polytopic, polytopic_hinf

setup_script(snakemake)
log = logging.getLogger("lmicontrol.polytopic_synthesis")
system, meta = read_affine_system(snakemake.input.plant)
plant, cover = descriptor_to_polytopic(system, meta["nmeas"], meta["ncon"])
options = PolytopicOptions.from_config(snakemake.params.options)
if "seed" not in snakemake.params.options.get("verify", {}):
    options = replace(options, verify=replace(options.verify, seed=snakemake.params.seed))
result = polytopic_hinf(plant, frozen_plant=cover.frozen_plant, options=options)
log.info("gamma %.6g (LMI %.6g), order %d, worst verified norm %.6g over %d points", result.gamma,
         result.gamma_lmi, result.order, result.max_verified_norm, len(result.verification))
Ks = result.vertex_controllers
stack = {key: np.stack([np.asarray(getattr(K, key), float) for K in Ks]) for key in "ABCD"}
convention = ("u = K(p) e (positive feedback on e = r - q), K(p) = sum_i alpha_i(p) K_i with the multilinear "
              "coordinates alpha_i of p in the box; vertex i at corner i (first parameter slowest)")
corners = box_corners(system.box)
box = {"parameter_names": list(system.box.names), "parameter_lower": list(system.box.lower),
       "parameter_upper": list(system.box.upper)}
write_npz(snakemake.output.controller, **stack, corners=corners,
          metadata=np.array(json.dumps(dict(box, feedback=convention, gamma=float(result.gamma)), sort_keys=True)))
write_mat(snakemake.output.mat, dict(stack, corners=corners, gamma=result.gamma, feedback=convention, **box))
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
