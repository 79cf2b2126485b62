# Chapter 7: missile autopilot, LFT gain scheduling (design id missile_gs, method lft; lmicontrol.cases.missile).
from lmicontrol.cases import missile  # noqa: E402

# Headline numbers of this design go to results/summary.json once its figures are implemented.
if "fig7_3" in IMPLEMENTED_FIGURES:
    SUMMARY_SOURCES.update(
        missile_gs="results/missile_gs/synthesis.json",
        missile_gs_simulation="results/missile_gs/simulation_metrics.json",
    )


rule missile_gs_plant:
    input:
        lib=library("missile_gs_plant"),
    output:
        plant="results/missile_gs/plant.npz",
    params:
        config=config_sections(*missile.SECTIONS["missile_gs"]),
    log:
        "logs/missile_gs/plant.log",
    benchmark:
        "logs/benchmarks/missile_gs/plant.tsv",
    conda:
        ENV
    script:
        "../scripts/missile_gs_plant.py"


rule missile_trajectories:
    input:
        lib=library("missile_trajectories"),
    output:
        "results/missile_gs/trajectories.npz",
    params:
        config=config_sections("missile/parameter_bounds", "designs/missile_gs/simulation/t_final",
                               "designs/missile_gs/trajectory_1", "designs/missile_gs/trajectory_2"),
    log:
        "logs/missile_gs/trajectories.log",
    benchmark:
        "logs/benchmarks/missile_gs/trajectories.tsv",
    conda:
        ENV
    script:
        "../scripts/missile_trajectories.py"


rule missile_gs_simulation:
    input:
        lib=library("missile_simulation"),
        controller="results/missile_gs/controller.npz",
        trajectories="results/missile_gs/trajectories.npz",
    output:
        traces="results/missile_gs/simulation.npz",
        metrics="results/missile_gs/simulation_metrics.json",
    params:
        config=config_sections("missile/parameter_bounds", "designs/missile_gs/simulation",
                               "designs/missile_gs/trajectory_1", "designs/missile_gs/trajectory_2"),
    log:
        "logs/missile_gs/simulation.log",
    benchmark:
        "logs/benchmarks/missile_gs/simulation.tsv",
    conda:
        ENV
    script:
        "../scripts/missile_simulation.py"


rule plot_fig7_2:
    input:
        lib=library("fig7_2"),
        trajectories="results/missile_gs/trajectories.npz",
    output:
        pdf="figures/fig7_2.pdf",
        png=figure_report("figures/fig7_2.png"),
    params:
        config=config_sections("plots/dpi"),
    log:
        "logs/fig7_2.log",
    benchmark:
        "logs/benchmarks/fig7_2.tsv",
    conda:
        ENV
    script:
        "../scripts/fig7_2.py"


rule plot_fig7_3:
    input:
        lib=library("fig7_3"),
        traces="results/missile_gs/simulation.npz",
    output:
        pdf="figures/fig7_3.pdf",
        png=figure_report("figures/fig7_3.png"),
    params:
        config=config_sections("plots/dpi"),
    log:
        "logs/fig7_3.log",
    benchmark:
        "logs/benchmarks/fig7_3.tsv",
    conda:
        ENV
    script:
        "../scripts/fig7_3.py"
