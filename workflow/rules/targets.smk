# One named target per implemented figure: `snakemake -j2 fig6_2` builds
# figures/fig6_2.pdf and .png and only what they need.  Included last, so that
# every chapter has registered its figures.

for _tag in IMPLEMENTED_FIGURES:

    rule:
        name:
            _tag
        input:
            figure_outputs(_tag),
        localrule: True
        default_target: False
