"""LFT augmented plant of the RTAC gain-scheduled design (section 6.4)."""
import numpy as np

from lmicontrol.pipeline import setup_script
from lmicontrol.models import RTACParameters
from lmicontrol.lpv_plants import rtac_lft_plant
from lmicontrol.io import write_statespace

config = setup_script(snakemake)
weights = config["designs"]["rtac_gs"]["weights"]
bounds = config["rtac"]["gs_parameter_bounds"]
w3_inverse, wn_inverse = weights["W3"], weights["Wn"]
if w3_inverse["given"] != "inverse" or wn_inverse["given"] != "inverse" or wn_inverse.get("zeros") or wn_inverse.get("poles"):
    raise ValueError("designs/rtac_gs/weights: W3 and Wn must be given as inverses (section 6.4.1) and Wn static")
design = rtac_lft_plant(
    RTACParameters.from_config(config["rtac"]["parameters"]), p1_bounds=bounds["p1"], p2_bounds=bounds["p2"],
    w3_inverse_num=(w3_inverse["gain"] * np.poly(w3_inverse["zeros"])).tolist(),
    w3_inverse_den=np.poly(w3_inverse["poles"]).tolist(), wn_inverse=wn_inverse["gain"],
    noise=config["designs"]["rtac_gs"]["noise"])
box = design.lft.box
write_statespace(snakemake.output.plant, design.plant, block_sizes=design.block_sizes, r=design.lft.r,
                 nmeas=design.nmeas, ncon=design.ncon, parameter_names=list(box.names),
                 parameter_lower=list(box.lower), parameter_upper=list(box.upper), **design.info,
                 description=f"LFT plant (4.3.8): inputs [w_theta, {', '.join(design.info['w'])}, N], "
                             "outputs [z_theta, W3 theta, W3 z, theta, z]")
