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


# ---------------------------------------------------------------------------
# 6.3 H-infinity design at a fixed angle (design id rtac_hinf)
# ---------------------------------------------------------------------------
SUMMARY_SOURCES["rtac_hinf"] = "results/rtac_hinf/synthesis.json"
SUMMARY_SOURCES["rtac_hinf_impulse"] = "results/rtac_hinf/impulse_metrics.json"
SUMMARY_SOURCES["rtac_hinf_gamma_sweep"] = "results/rtac_hinf/gamma_sweep.json"


def rtac_sweep_angles():
    """Angles (deg) of the gamma(theta) sweep, formatted for file names."""
    import numpy as np

    sweep = config["designs"]["rtac_hinf"]["gamma_sweep"]
    angles = np.linspace(sweep["theta_min_deg"], sweep["theta_max_deg"], sweep["points"])
    return [f"{a:+08.3f}" for a in angles]


rule rtac_hinf_plant:
    output:
        plant="results/rtac_hinf/plant.npz",
        linear="results/rtac_hinf/linear_plant.npz",
    params:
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
    log:
        "logs/rtac_hinf/gamma_sweep/theta_{theta}.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/rtac_gamma_point.py"


# ... gather.
rule rtac_hinf_gamma_sweep:
    input:
        expand("results/rtac_hinf/gamma_sweep/theta_{theta}.json", theta=rtac_sweep_angles()),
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
    log:
        "logs/fig6_7.log",
    conda:
        "../envs/lmicontrol.yaml"
    script:
        "../scripts/fig6_7.py"
