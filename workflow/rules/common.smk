# Rules shared by every chapter: provenance and the gathered summary.


rule environment:
    output:
        "results/environment.json",
    log:
        "logs/environment.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/environment.py"


rule summary:
    input:
        lambda wildcards: list(SUMMARY_SOURCES.values()),
    output:
        "results/summary.json",
    params:
        sources=lambda wildcards: SUMMARY_SOURCES,
    log:
        "logs/summary.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/summary.py"
