"""det H(q2) over q2 in [0, 2 pi] (Appendix B, (B.0.1)): samples for Figure B.1 and its metrics.

Imports the model only (not lmicontrol.cases.manipulator), so that Figure B.1
depends on no synthesis or interconnection code.
"""
import numpy as np

from lmicontrol.files import write_json, write_npz
from lmicontrol.models.manipulator import ManipulatorParameters, TwoLinkManipulator
from lmicontrol.pipeline import setup_script

config = setup_script(snakemake)
robot = TwoLinkManipulator(ManipulatorParameters.from_config(config["manipulator"]["parameters"]))
q2 = np.linspace(0.0, 2.0 * np.pi, config["manipulator"]["determinant_plot"]["points"])
det = robot.inertia_determinant(q2)
# the minimum of (B.0.1) is analytic: (a3 cos q2 + a4 sin q2)^2 peaks at a3^2 + a4^2
a1, a2, a3, a4 = robot.params.inertia_constants
det_min_exact = a1 * a2 - a2 ** 2 - (a3 ** 2 + a4 ** 2)
q2_at_min = np.mod(np.arctan2(a4, a3), np.pi)
write_npz(snakemake.output.samples, q2=q2, det=det, det_min=det_min_exact, q2_at_min=q2_at_min)
write_json(snakemake.output.metrics, {
    "det_min": float(det_min_exact),
    "det_min_sampled": float(det.min()),
    "det_max": float(a1 * a2 - a2 ** 2),
    "q2_at_min_deg": float(np.rad2deg(q2_at_min)),
    "always_positive": bool(det.min() > 0),
    "inertia_constants": [a1, a2, a3, a4],
})
