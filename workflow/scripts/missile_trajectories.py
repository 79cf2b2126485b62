"""Parameter trajectories 1 and 2 of section 7.3.2 (Figure 7.2), sampled for plots and checks."""
import numpy as np

from lmicontrol.cases import missile
from lmicontrol.files import write_npz
from lmicontrol.pipeline import setup_script

config = setup_script(snakemake)
design = config["designs"]["missile_gs"]
t = np.linspace(0.0, design["simulation"]["t_final"], 4001)
arrays = {"t": t}
for name, trajectory in missile.trajectories(design).items():
    z_alpha, m_alpha = trajectory(t)
    arrays[f"{name}_Z_alpha"], arrays[f"{name}_M_alpha"] = z_alpha, m_alpha
bounds = config["missile"]["parameter_bounds"]
arrays["Z_alpha_bounds"], arrays["M_alpha_bounds"] = np.asarray(bounds["Z_alpha"]), np.asarray(bounds["M_alpha"])
write_npz(snakemake.output[0], **arrays)
