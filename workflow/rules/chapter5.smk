# Chapter 5: two-link robot manipulator.

TABLES += ["results/tables/table5_1.md", "results/tables/table5_2.md"]


rule table5_1:
    output:
        "results/tables/table5_1.md",
    params:
        table="5.1",
    log:
        "logs/table5_1.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/tables.py"


rule table5_2:
    output:
        "results/tables/table5_2.md",
    params:
        table="5.2",
    log:
        "logs/table5_2.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/tables.py"
