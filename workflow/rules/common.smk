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


# Thesis values (references only) next to the reproduced numbers, and the figure list.
rule reproduction_report:
    input:
        summary="results/summary.json",
        thesis_values="config/thesis_values.yaml",
        figures="config/figures.yaml",
    output:
        report="results/reproduction_report.md",
    log:
        "logs/reproduction_report.log",
    localrule: True
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/reproduction_report.py"


# H-infinity synthesis by LMIs (section 3.5.3) for any design whose augmented
# plant is cached as results/{design}/plant.npz.  The controller is verified
# independently (stability and closed-loop norm by a second method) before it
# is written.
rule hinf_synthesis:
    input:
        plant="results/{design}/plant.npz",
    output:
        controller="results/{design}/controller.npz",
        mat="results/{design}/controller.mat",
        metrics="results/{design}/synthesis.json",
    wildcard_constraints:
        design="manip_hinf|rtac_hinf",
    params:
        options=lambda wildcards: config["designs"][wildcards.design].get("synthesis", {}),
    log:
        "logs/{design}/hinf_synthesis.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/hinf_synthesis.py"


# LFT gain-scheduled synthesis (section 4.3) for any design whose LFT plant is
# cached as results/{design}/plant.npz.  Verified at the corners and at random
# frozen parameter values before it is written.
rule lft_synthesis:
    input:
        plant="results/{design}/plant.npz",
    output:
        controller="results/{design}/controller.npz",
        mat="results/{design}/controller.mat",
        metrics="results/{design}/synthesis.json",
    wildcard_constraints:
        design="missile_gs|rtac_gs",
    params:
        options=lambda wildcards: config["designs"][wildcards.design].get("synthesis", {}),
        seed=config["numerics"]["random_seed"],
    log:
        "logs/{design}/lft_synthesis.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/lft_synthesis.py"


# Polytopic gain-scheduled synthesis (section 4.2, hinfgs) for any design whose
# descriptor LPV plant is cached as results/{design}/plant.npz.  Verified at the
# vertices and at seeded random frozen points on the true descriptor plant.
rule polytopic_synthesis:
    input:
        plant="results/{design}/plant.npz",
    output:
        controller="results/{design}/controller.npz",
        mat="results/{design}/controller.mat",
        metrics="results/{design}/synthesis.json",
    wildcard_constraints:
        design="manip_lpv",
    params:
        options=lambda wildcards: config["designs"][wildcards.design].get("synthesis", {}),
        seed=config["numerics"]["random_seed"],
    log:
        "logs/{design}/polytopic_synthesis.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/polytopic_synthesis.py"
