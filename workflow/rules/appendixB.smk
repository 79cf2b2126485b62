# Appendix B: non-singularity of the manipulator inertia matrix.

SUMMARY_SOURCES["figB_1"] = "results/manipulator/determinant_metrics.json"


rule manipulator_determinant:
    input:
        lib=library("manipulator_determinant"),
    output:
        samples="results/manipulator/determinant.npz",
        metrics="results/manipulator/determinant_metrics.json",
    params:
        config=config_sections("manipulator/parameters", "manipulator/determinant_plot"),
    log:
        "logs/manipulator/determinant.log",
    benchmark:
        "logs/benchmarks/manipulator/determinant.tsv",
    conda:
        ENV
    script:
        "../scripts/manipulator_determinant.py"


rule plot_figB_1:
    input:
        lib=library("figB_1"),
        samples="results/manipulator/determinant.npz",
    output:
        pdf="figures/figB_1.pdf",
        png=figure_report("figures/figB_1.png"),
    params:
        config=config_sections("plots/dpi"),
    log:
        "logs/figB_1.log",
    benchmark:
        "logs/benchmarks/figB_1.tsv",
    conda:
        ENV
    script:
        "../scripts/figB_1.py"
