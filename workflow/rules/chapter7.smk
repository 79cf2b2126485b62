# Chapter 7: missile autopilot, LFT gain scheduling (design id missile_gs).

# Headline numbers of this design go to results/summary.json once its figures are implemented.
if "fig7_3" in IMPLEMENTED_FIGURES:
    SUMMARY_SOURCES.update(
        missile_gs="results/missile_gs/synthesis.json",
        missile_gs_simulation="results/missile_gs/simulation_metrics.json",
    )


rule missile_gs_plant:
    output:
        plant="results/missile_gs/plant.npz",
    params:
        config=config_sections("missile", "designs/missile_gs/weights"),
    log:
        "logs/missile_gs/plant.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/missile_gs_plant.py"


rule missile_trajectories:
    output:
        "results/missile_gs/trajectories.npz",
    params:
        config=config_sections("missile", "designs/missile_gs"),
    log:
        "logs/missile_gs/trajectories.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/missile_trajectories.py"


rule missile_gs_simulation:
    input:
        controller="results/missile_gs/controller.npz",
        trajectories="results/missile_gs/trajectories.npz",
    output:
        traces="results/missile_gs/simulation.npz",
        metrics="results/missile_gs/simulation_metrics.json",
    params:
        config=config_sections("missile", "designs/missile_gs"),
    log:
        "logs/missile_gs/simulation.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/missile_simulation.py"


rule plot_fig7_2:
    input:
        trajectories="results/missile_gs/trajectories.npz",
    output:
        pdf="figures/fig7_2.pdf",
        png="figures/fig7_2.png",
    params:
        config=config_sections("plots"),
    log:
        "logs/fig7_2.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/fig7_2.py"


rule plot_fig7_3:
    input:
        traces="results/missile_gs/simulation.npz",
    output:
        pdf="figures/fig7_3.pdf",
        png="figures/fig7_3.png",
    params:
        config=config_sections("plots"),
    log:
        "logs/fig7_3.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/fig7_3.py"


# ---------------------------------------------------------------------------
# Block diagrams and sketches (figures of kind "diagram"), drawn by lmicontrol.diagrams
# ---------------------------------------------------------------------------

rule diagram_fig7_1:
    output:
        pdf="figures/fig7_1.pdf",
        png="figures/fig7_1.png",
    params:
        config=config_sections("missile/parameter_bounds", "plots"),
    log:
        "logs/fig7_1.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig7_1.py"
