"""LFT augmented plant of the missile autopilot (chapter 7, (7.3.1)-(7.3.3))."""
from lmicontrol.pipeline import setup_script
from lmicontrol.lpv_plants import missile_lft_plant
from lmicontrol.io import write_statespace

config = setup_script(snakemake)
weights = config["designs"]["missile_gs"]["weights"]
bounds = config["missile"]["parameter_bounds"]
design = missile_lft_plant(z_alpha_bounds=bounds["Z_alpha"], m_alpha_bounds=bounds["M_alpha"],
                           w1_num=weights["W1"]["num"], w1_den=weights["W1"]["den"],
                           w2_num=weights["W2"]["num"], w2_den=weights["W2"]["den"])
box = design.lft.box
write_statespace(snakemake.output.plant, design.plant, block_sizes=design.block_sizes, r=design.lft.r,
                 nmeas=design.nmeas, ncon=design.ncon, parameter_names=list(box.names),
                 parameter_lower=list(box.lower), parameter_upper=list(box.upper), **design.info,
                 description="LFT plant (4.3.8): inputs [w_theta, r, delta_m], outputs [z_theta, z1, z2, e, q]")
