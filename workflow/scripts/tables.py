"""Render Tables 5.1, 5.2, 6.1, 6.2 of the thesis as Markdown from config/config.yaml."""
from lmicontrol.pipeline import setup_script
from lmicontrol.files import write_text

config = setup_script(snakemake)
table = snakemake.wildcards.table.replace("_", ".")          # 5_1 -> 5.1


def markdown(title, header, rows):
    lines = [f"**{title}**", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


if table == "5.1":
    p = config["manipulator"]["parameters"]
    labels = [("m1", "m_1", "kg"), ("me", "m_e", "kg"), ("I1", "I_1", "kg m^2"), ("Ie", "I_e", "kg m^2"),
              ("l1", "l_1", "m"), ("lc1", "l_c1", "m"), ("lce", "l_ce", "m"), ("delta_e_deg", "delta_e", "deg")]
    text = markdown("Table 5.1: Parametric values used for simulation", ["Parameter", "Value", "Units"],
                    [(sym, f"{p[key]:g}", unit) for key, sym, unit in labels])
elif table == "5.2":
    b = config["manipulator"]["lpv"]["parameter_bounds"]
    text = markdown("Table 5.2: Bounds on parameters for synthesis", ["Parameter", "Bound"],
                    [(name, f"\\|{name}\\| <= {hi:g}" if lo == -hi else f"{lo:g} to {hi:g}")
                     for name, (lo, hi) in b.items()])
elif table == "6.1":
    p = config["rtac"]["parameters"]
    labels = [("Cart mass", "M", "kg"), ("Arm mass", "m", "kg"), ("Arm eccentricity", "e", "m"),
              ("Arm inertia", "I", "kg m^2"), ("Spring stiffness", "k", "N/m"),
              ("Coupling parameter", "epsilon", "-")]
    text = markdown("Table 6.1: Parameter values", ["Description", "Parameter", "Value", "Units"],
                    [(desc, key, f"{p[key]:g}", unit) for desc, key, unit in labels])
elif table == "6.2":
    b = config["rtac"]["gs_parameter_bounds"]
    text = markdown("Table 6.2: Parameter bounds for controller design", ["Parameter", "Bound"],
                    [(name, f"\\|{name}\\| <= {hi:g}" if lo == -hi else f"{lo:g} to {hi:g}")
                     for name, (lo, hi) in b.items()])
else:
    raise ValueError(f"unknown table {table!r}: expected one of 5.1, 5.2, 6.1, 6.2")
write_text(snakemake.output[0], text)
