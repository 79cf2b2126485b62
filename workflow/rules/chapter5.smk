# Chapter 5: two-link robot manipulator.

TABLES += ["results/tables/table5_1.md", "results/tables/table5_2.md"]


rule table5_1:
    output:
        "results/tables/table5_1.md",
    params:
        config=config_sections("manipulator/parameters"),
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
        config=config_sections("manipulator/lpv/parameter_bounds"),
        table="5.2",
    log:
        "logs/table5_2.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/tables.py"


# ---------------------------------------------------------------------------
# 5.4.1 Mixed-sensitivity H-infinity design (design id manip_hinf)
# ---------------------------------------------------------------------------
# Headline numbers of this design go to results/summary.json once its figures are implemented.
if "fig5_4" in IMPLEMENTED_FIGURES:
    SUMMARY_SOURCES.update(
        manip_hinf="results/manip_hinf/synthesis.json",
        manip_hinf_linear="results/manip_hinf/linear_metrics.json",
        manip_hinf_nonlinear="results/manip_hinf/nonlinear_metrics.json",
    )


rule manip_hinf_plant:
    output:
        plant="results/manip_hinf/plant.npz",
        linear="results/manip_hinf/linear_plant.npz",
    params:
        config=config_sections("manipulator/parameters", "designs/manip_hinf"),
    log:
        "logs/manip_hinf/plant.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/manip_hinf_plant.py"


rule manip_hinf_linear_analysis:
    input:
        controller="results/manip_hinf/controller.npz",
    output:
        traces="results/manip_hinf/linear_steps.npz",
        metrics="results/manip_hinf/linear_metrics.json",
    params:
        config=config_sections("manipulator/parameters", "designs/manip_hinf"),
    log:
        "logs/manip_hinf/linear_analysis.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/manip_linear_analysis.py"


rule manip_hinf_nonlinear:
    input:
        controller="results/manip_hinf/controller.npz",
    output:
        traces="results/manip_hinf/nonlinear_sim.npz",
        metrics="results/manip_hinf/nonlinear_metrics.json",
    params:
        config=config_sections("manipulator/parameters"),
        settings=lambda wildcards: config["designs"]["manip_hinf"]["nonlinear"],
    log:
        "logs/manip_hinf/nonlinear.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/manip_nonlinear_sim.py"


rule plot_manip_hinf_frequency:
    input:
        linear="results/manip_hinf/linear_plant.npz",
        controller="results/manip_hinf/controller.npz",
    output:
        "figures/{fig}.pdf",
        "figures/{fig}.png",
    wildcard_constraints:
        fig="fig5_4|fig5_5|fig5_6|fig5_9|fig5_10",
    params:
        config=config_sections("manipulator/parameters", "designs/manip_hinf", "plots"),
    log:
        "logs/{fig}.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/manip_hinf_frequency_figures.py"


rule plot_manip_hinf_steps:
    input:
        traces="results/manip_hinf/linear_steps.npz",
    output:
        "figures/{fig}.pdf",
        "figures/{fig}.png",
    wildcard_constraints:
        fig="fig5_7|fig5_8",
    params:
        config=config_sections("plots"),
    log:
        "logs/{fig}.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/manip_step_figures.py"


rule plot_fig5_11:
    input:
        traces="results/manip_hinf/nonlinear_sim.npz",
    output:
        pdf="figures/fig5_11.pdf",
        png="figures/fig5_11.png",
    params:
        config=config_sections("plots"),
        title="Nonlinear simulation with the H-infinity controller",
    log:
        "logs/fig5_11.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/manip_nonlinear_figure.py"


# ---------------------------------------------------------------------------
# 5.4.3 Polytopic gain-scheduled design (design id manip_lpv)
# ---------------------------------------------------------------------------
if "fig5_25" in IMPLEMENTED_FIGURES:
    SUMMARY_SOURCES.update(
        manip_lpv="results/manip_lpv/synthesis.json",
        manip_lpv_step="results/manip_lpv/lpv_step_metrics.json",
        manip_lpv_nonlinear="results/manip_lpv/nonlinear_metrics.json",
    )


rule manip_lpv_plant:
    output:
        plant="results/manip_lpv/plant.npz",
    params:
        config=config_sections("manipulator/parameters", "manipulator/lpv", "designs/manip_lpv/weights"),
    log:
        "logs/manip_lpv/plant.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/manip_lpv_plant.py"


rule manip_lpv_simulation:
    input:
        controller="results/manip_lpv/controller.npz",
    output:
        traces="results/manip_lpv/{run}.npz",
        metrics="results/manip_lpv/{run}_metrics.json",
    wildcard_constraints:
        run="lpv_step|nonlinear",
    params:
        mode=lambda wildcards: wildcards.run,
        settings=lambda wildcards: config["designs"]["manip_lpv"][wildcards.run],
        config=config_sections("manipulator/parameters", "manipulator/lpv"),
    log:
        "logs/manip_lpv/{run}.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/manip_lpv_simulation.py"


rule plot_fig5_24:
    output:
        pdf="figures/fig5_24.pdf",
        png="figures/fig5_24.png",
    params:
        config=config_sections("manipulator/lpv", "plots"),
    log:
        "logs/fig5_24.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/fig5_24.py"


rule plot_fig5_25:
    input:
        traces="results/manip_lpv/lpv_step.npz",
    output:
        pdf="figures/fig5_25.pdf",
        png="figures/fig5_25.png",
    params:
        config=config_sections("plots"),
        title="Gain-scheduled controller, LPV loop: step (0.01, 0.01) rad,\np(t) on the spiral of Figure 5.24",
        log_time=False,
    log:
        "logs/fig5_25.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/manip_lpv_figures.py"


rule plot_fig5_26:
    input:
        traces="results/manip_lpv/nonlinear.npz",
    output:
        pdf="figures/fig5_26.pdf",
        png="figures/fig5_26.png",
    params:
        config=config_sections("plots"),
        title="Nonlinear simulation with the gain-scheduled controller:\n(0, 0) to (30, 60) deg",
        log_time=False,
    log:
        "logs/fig5_26.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/manip_lpv_figures.py"


# ---------------------------------------------------------------------------
# Block diagrams and sketches (figures of kind "diagram"), drawn by lmicontrol.diagrams
# ---------------------------------------------------------------------------

rule diagram_fig5_1:
    output:
        pdf="figures/fig5_1.pdf",
        png="figures/fig5_1.png",
    params:
        config=config_sections("manipulator/parameters", "plots"),
    log:
        "logs/fig5_1.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig5_1.py"


rule diagram_fig5_2:
    output:
        pdf="figures/fig5_2.pdf",
        png="figures/fig5_2.png",
    params:
        config=config_sections("designs/manip_hinf/q2_deg", "plots"),
    log:
        "logs/fig5_2.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig5_2.py"


rule diagram_fig5_3:
    output:
        pdf="figures/fig5_3.pdf",
        png="figures/fig5_3.png",
    params:
        config=config_sections("plots"),
    log:
        "logs/fig5_3.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig5_3.py"


rule diagram_fig5_12:
    output:
        pdf="figures/fig5_12.pdf",
        png="figures/fig5_12.png",
    params:
        config=config_sections("plots"),
    log:
        "logs/fig5_12.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig5_12.py"


rule diagram_fig5_21:
    output:
        pdf="figures/fig5_21.pdf",
        png="figures/fig5_21.png",
    params:
        config=config_sections("manipulator/lpv/prefilter_time_constant", "plots"),
    log:
        "logs/fig5_21.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig5_21.py"


rule diagram_fig5_22:
    output:
        pdf="figures/fig5_22.pdf",
        png="figures/fig5_22.png",
    params:
        config=config_sections("manipulator/lpv/prefilter_time_constant", "plots"),
    log:
        "logs/fig5_22.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig5_22.py"


rule diagram_fig5_23:
    output:
        pdf="figures/fig5_23.pdf",
        png="figures/fig5_23.png",
    params:
        config=config_sections("manipulator/lpv/parameter_bounds", "manipulator/lpv/prefilter_time_constant", "plots"),
    log:
        "logs/fig5_23.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig5_23.py"
