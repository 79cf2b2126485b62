"""LFT augmented plant of the RTAC gain-scheduled design (section 6.4)."""
from lmicontrol.pipeline import setup_script
from lmicontrol.case_studies import design_weights
from lmicontrol.errors import ConfigError
from lmicontrol.models import RTACParameters
from lmicontrol.lpv_plants import rtac_lft_plant
from lmicontrol.io import write_statespace

config = setup_script(snakemake)
bounds = config["rtac"]["gs_parameter_bounds"]
weights = design_weights(config, "rtac_gs")
w3_inverse, wn = weights["W3"].inverse(), weights["Wn"]
if len(wn.num) != 1 or len(wn.den) != 1:
    raise ConfigError("designs/rtac_gs/weights/Wn must be a static gain (section 6.4.1)")
design = rtac_lft_plant(
    RTACParameters.from_config(config["rtac"]["parameters"]), p1_bounds=bounds["p1"], p2_bounds=bounds["p2"],
    w3_inverse_num=list(w3_inverse.num), w3_inverse_den=list(w3_inverse.den), wn_inverse=wn.den[0] / wn.num[0],
    noise=config["designs"]["rtac_gs"]["noise"])
box = design.lft.box
write_statespace(snakemake.output.plant, design.plant, block_sizes=design.block_sizes, r=design.lft.r,
                 nmeas=design.nmeas, ncon=design.ncon, parameter_names=list(box.names),
                 parameter_lower=list(box.lower), parameter_upper=list(box.upper), **design.info,
                 description=f"LFT plant (4.3.8): inputs [w_theta, {', '.join(design.info['w'])}, N], "
                             "outputs [z_theta, W3 theta, W3 z, theta, z]")
