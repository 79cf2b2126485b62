# Chapter 6: RTAC benchmark.

TABLES += ["results/tables/table6_1.md", "results/tables/table6_2.md"]
SUMMARY_SOURCES["fig6_2"] = "results/rtac/open_loop_metrics.json"


rule table6_1:
    output:
        "results/tables/table6_1.md",
    params:
        config=config_sections("rtac/parameters"),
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
        config=config_sections("rtac/gs_parameter_bounds"),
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
    params:
        config=config_sections("rtac/parameters", "rtac/open_loop_sigma"),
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
    params:
        config=config_sections("rtac", "plots"),
    log:
        "logs/fig6_2.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/fig6_2.py"


# ---------------------------------------------------------------------------
# 6.3 H-infinity design at a fixed angle (design id rtac_hinf)
# ---------------------------------------------------------------------------
# Headline numbers of this design go to results/summary.json once its figures are implemented.
if "fig6_5" in IMPLEMENTED_FIGURES:
    SUMMARY_SOURCES.update(
        rtac_hinf="results/rtac_hinf/synthesis.json",
        rtac_hinf_impulse="results/rtac_hinf/impulse_metrics.json",
        rtac_hinf_gamma_sweep="results/rtac_hinf/gamma_sweep.json",
    )


RTAC_SWEEP = config["designs"]["rtac_hinf"]["gamma_sweep"]
RTAC_SWEEP_ANGLES = sweep_values(RTAC_SWEEP["theta_min_deg"], RTAC_SWEEP["theta_max_deg"], RTAC_SWEEP["points"])


rule rtac_hinf_plant:
    output:
        plant="results/rtac_hinf/plant.npz",
        linear="results/rtac_hinf/linear_plant.npz",
    params:
        config=config_sections("rtac/parameters", "designs/rtac_hinf"),
        theta_deg=config["designs"]["rtac_hinf"]["theta_deg"],
    log:
        "logs/rtac_hinf/plant.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/rtac_hinf_plant.py"


rule rtac_hinf_impulse:
    input:
        linear="results/rtac_hinf/linear_plant.npz",
        controller="results/rtac_hinf/controller.npz",
    output:
        traces="results/rtac_hinf/impulse.npz",
        metrics="results/rtac_hinf/impulse_metrics.json",
    params:
        config=config_sections("designs/rtac_hinf/analysis"),
    log:
        "logs/rtac_hinf/impulse.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/rtac_impulse.py"


# Scatter: one synthesis per angle (parallel with -j2 or on a cluster) ...
rule rtac_hinf_gamma_point:
    output:
        "results/rtac_hinf/gamma_sweep/theta_{theta}.json",
    wildcard_constraints:
        theta=r"[+-]\d{3}\.\d{3}",
    params:
        config=config_sections("rtac/parameters", "designs/rtac_hinf"),
    log:
        "logs/rtac_hinf/gamma_sweep/theta_{theta}.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/rtac_gamma_point.py"


# ... gather.
rule rtac_hinf_gamma_sweep:
    input:
        expand("results/rtac_hinf/gamma_sweep/theta_{theta}.json", theta=RTAC_SWEEP_ANGLES),
    output:
        "results/rtac_hinf/gamma_sweep.json",
    log:
        "logs/rtac_hinf/gamma_sweep.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/gather_gamma_sweep.py"


rule plot_fig6_5:
    input:
        linear="results/rtac_hinf/linear_plant.npz",
        controller="results/rtac_hinf/controller.npz",
    output:
        pdf="figures/fig6_5.pdf",
        png="figures/fig6_5.png",
    params:
        config=config_sections("designs/rtac_hinf", "plots"),
    log:
        "logs/fig6_5.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/fig6_5.py"


rule plot_fig6_6:
    input:
        traces="results/rtac_hinf/impulse.npz",
    output:
        pdf="figures/fig6_6.pdf",
        png="figures/fig6_6.png",
    params:
        config=config_sections("plots"),
    log:
        "logs/fig6_6.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/fig6_6.py"


rule plot_fig6_7:
    input:
        sweep="results/rtac_hinf/gamma_sweep.json",
        design="results/rtac_hinf/synthesis.json",
    output:
        pdf="figures/fig6_7.pdf",
        png="figures/fig6_7.png",
    params:
        config=config_sections("designs/rtac_hinf", "plots"),
    log:
        "logs/fig6_7.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/fig6_7.py"


# ---------------------------------------------------------------------------
# 6.4 LFT gain-scheduled design (design id rtac_gs)
# ---------------------------------------------------------------------------
if "fig6_11" in IMPLEMENTED_FIGURES:
    SUMMARY_SOURCES.update(
        rtac_gs="results/rtac_gs/synthesis.json",
        rtac_gs_simulations="results/rtac_gs/simulation_metrics.json",
    )
RTAC_GS_RUNS = list(config["designs"]["rtac_gs"]["simulations"])


rule rtac_gs_plant:
    output:
        plant="results/rtac_gs/plant.npz",
    params:
        config=config_sections("rtac/parameters", "rtac/gs_parameter_bounds", "designs/rtac_gs/weights",
                               "designs/rtac_gs/noise"),
    log:
        "logs/rtac_gs/plant.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/rtac_gs_plant.py"


rule rtac_gs_simulation:
    input:
        controller="results/rtac_gs/controller.npz",
    output:
        traces="results/rtac_gs/simulation_{run}.npz",
        metrics="results/rtac_gs/simulation_{run}.json",
    wildcard_constraints:
        run="|".join(RTAC_GS_RUNS),
    params:
        config=config_sections("rtac/parameters", "designs/rtac_gs"),
    log:
        "logs/rtac_gs/simulation_{run}.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/rtac_gs_simulation.py"


rule rtac_gs_simulation_metrics:
    input:
        expand("results/rtac_gs/simulation_{run}.json", run=RTAC_GS_RUNS),
    output:
        "results/rtac_gs/simulation_metrics.json",
    params:
        runs=RTAC_GS_RUNS,
    log:
        "logs/rtac_gs/simulation_metrics.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/gather_runs.py"


rule plot_fig6_10:
    input:
        plant="results/rtac_gs/plant.npz",
        controller="results/rtac_gs/controller.npz",
    output:
        pdf="figures/fig6_10.pdf",
        png="figures/fig6_10.png",
    params:
        config=config_sections("rtac/parameters", "designs/rtac_gs", "plots"),
    log:
        "logs/fig6_10.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/fig6_10.py"


rule plot_rtac_gs_response:
    input:
        traces=lambda wildcards: {"fig6_11": "results/rtac_gs/simulation_sin_2pi.npz",
                                  "fig6_12": "results/rtac_gs/simulation_sin_12.npz",
                                  "fig6_14": "results/rtac_gs/simulation_impulse.npz"}[wildcards.fig],
    output:
        "figures/{fig}.pdf",
        "figures/{fig}.png",
    wildcard_constraints:
        fig="fig6_11|fig6_12|fig6_14",
    params:
        config=config_sections("plots"),
    log:
        "logs/{fig}.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/rtac_gs_response_figure.py"


rule plot_rtac_gs_parameter:
    input:
        traces=lambda wildcards: {"fig6_13": "results/rtac_gs/simulation_sin_12.npz",
                                  "fig6_15": "results/rtac_gs/simulation_impulse.npz"}[wildcards.fig],
    output:
        "figures/{fig}.pdf",
        "figures/{fig}.png",
    wildcard_constraints:
        fig="fig6_13|fig6_15",
    params:
        config=config_sections("plots", "rtac/gs_parameter_bounds"),
    log:
        "logs/{fig}.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/rtac_gs_parameter_figure.py"


# ---------------------------------------------------------------------------
# Block diagrams and sketches (figures of kind "diagram"), drawn by lmicontrol.diagrams
# ---------------------------------------------------------------------------

rule diagram_fig6_1:
    output:
        pdf="figures/fig6_1.pdf",
        png="figures/fig6_1.png",
    params:
        config=config_sections("plots"),
    log:
        "logs/fig6_1.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig6_1.py"


rule diagram_fig6_3:
    output:
        pdf="figures/fig6_3.pdf",
        png="figures/fig6_3.png",
    params:
        config=config_sections("designs/rtac_hinf/theta_deg", "plots"),
    log:
        "logs/fig6_3.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig6_3.py"


rule diagram_fig6_4:
    output:
        pdf="figures/fig6_4.pdf",
        png="figures/fig6_4.png",
    params:
        config=config_sections("plots"),
    log:
        "logs/fig6_4.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig6_4.py"


rule diagram_fig6_8:
    output:
        pdf="figures/fig6_8.pdf",
        png="figures/fig6_8.png",
    params:
        config=config_sections("designs/rtac_gs/noise", "plots"),
    log:
        "logs/fig6_8.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig6_8.py"


rule diagram_fig6_9:
    output:
        pdf="figures/fig6_9.pdf",
        png="figures/fig6_9.png",
    params:
        config=config_sections("rtac/gs_parameter_bounds", "designs/rtac_gs/noise", "plots"),
    log:
        "logs/fig6_9.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/diagram_fig6_9.py"
