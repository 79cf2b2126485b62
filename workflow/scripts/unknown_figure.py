"""Target of any `fig...` name that is not an implemented figure: a clear error, nothing written."""
name = "fig" + snakemake.wildcards.name
implemented = ", ".join(snakemake.params.implemented)
if name in snakemake.params.planned:
    raise SystemExit(f"{name} is a figure of the thesis that this pipeline does not build yet "
                     f"(see config/figures.yaml). Figures it builds: {implemented}")
raise SystemExit(f"unknown figure {name!r}: figure targets are named fig<chapter>_<number> "
                 f"(figB_1 for Appendix B). Figures this pipeline builds: {implemented}")
