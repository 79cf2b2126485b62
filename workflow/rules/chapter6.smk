# Chapter 6: RTAC benchmark.

TABLES += ["results/tables/table6_1.md", "results/tables/table6_2.md"]
SUMMARY_SOURCES["fig6_2"] = "results/rtac/open_loop_metrics.json"


rule table6_1:
    output:
        "results/tables/table6_1.md",
    params:
        table="6.1",
    log:
        "logs/table6_1.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/tables.py"


rule table6_2:
    output:
        "results/tables/table6_2.md",
    params:
        table="6.2",
    log:
        "logs/table6_2.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/tables.py"


rule rtac_linearize_open_loop:
    output:
        plant="results/rtac/open_loop_plant.npz",
    log:
        "logs/rtac_linearize_open_loop.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/rtac_linearize.py"


rule plot_fig6_2:
    input:
        plant="results/rtac/open_loop_plant.npz",
    output:
        pdf="figures/fig6_2.pdf",
        png="figures/fig6_2.png",
        metrics="results/rtac/open_loop_metrics.json",
    log:
        "logs/fig6_2.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/fig6_2.py"
