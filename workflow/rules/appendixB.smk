# Appendix B: non-singularity of the manipulator inertia matrix.

SUMMARY_SOURCES["figB_1"] = "results/manipulator/determinant_metrics.json"


rule plot_figB_1:
    output:
        pdf="figures/figB_1.pdf",
        png="figures/figB_1.png",
        metrics="results/manipulator/determinant_metrics.json",
    params:
        config=config_sections("manipulator", "plots"),
    log:
        "logs/figB_1.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/figB_1.py"
