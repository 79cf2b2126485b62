# One named target per implemented figure: `snakemake -j2 fig6_2` builds
# figures/fig6_2.pdf and .png and only what they need.  Included last, so that
# every case study has registered its rules; the targets come from config/figures.yaml.

_rule_names = {r.name for r in workflow.rules}
_unassigned = [f"{tag} (rule {FIGURES[tag].get('rule')!r})" for tag in IMPLEMENTED_FIGURES
               if FIGURES[tag].get("rule") not in _rule_names]
if _unassigned:
    raise WorkflowError("config/figures.yaml: implemented figures without an existing drawing rule: "
                        + ", ".join(_unassigned))

for _tag in IMPLEMENTED_FIGURES:

    rule:
        name:
            _tag
        input:
            figure_outputs(_tag),
        localrule: True
        default_target: False


# Any other `fig...` target is not a figure this pipeline builds: fail with the list of those it does.
rule unknown_figure:
    input:
        lib=library("unknown_figure"),
    output:
        "fig{name}",
    wildcard_constraints:
        name=r"[^/.]+",
    params:
        implemented=IMPLEMENTED_FIGURES,
        planned=[tag for tag, fig in FIGURES.items() if fig["status"] != "implemented"],
    log:
        "logs/unknown_figure_{name}.log",
    localrule: True
    conda:
        ENV
    script:
        "../scripts/unknown_figure.py"
