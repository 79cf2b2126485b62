"""The workflow glue: config views of a rule's declared sections, the library-import walk, registry helpers."""
from pathlib import Path

import pytest

from lmicontrol.cases import manipulator, missile, rtac
from lmicontrol.errors import ConfigError, UndeclaredConfigError
from lmicontrol.pipeline import (check_library_inputs, chunks, config_sections, declared_config, designs_with_method,
                                 figures_drawn_by, library_sources, lookup)

REPO = Path(__file__).resolve().parents[2]
SCRIPTS = REPO / "workflow" / "scripts"


def test_config_view_gives_declared_sections_only(config):
    view = declared_config(config_sections(config, "manipulator/parameters", "designs/manip_hinf/q2_deg"),
                           rule="manip_hinf_plant")
    assert view["manipulator"]["parameters"]["me"] == 2.0                 # Table 5.1
    assert view["designs"]["manip_hinf"]["q2_deg"] == 180.0               # section 5.4.1
    for read in (lambda: view["designs"]["manip_hinf"]["weights"], lambda: view["rtac"],
                 lambda: view["designs"]["manip_hinf"].get("synthesis", {}),
                 lambda: "weights" in view["designs"]["manip_hinf"]):
        with pytest.raises(UndeclaredConfigError) as exc:
            read()
        assert "rule 'manip_hinf_plant'" in str(exc.value) and "config_sections" in str(exc.value)
    with pytest.raises(KeyError, match="designs/manip_hinf/weights"):       # a KeyError, as for a dict
        view["designs"]["manip_hinf"]["weights"]
    with pytest.raises(TypeError, match="partly declared"):
        list(view["designs"])


def test_config_view_parent_section_covers_children(config):
    view = declared_config(config_sections(config, "designs/rtac_gs", "designs/rtac_gs/noise"), rule="r")
    assert view["designs"]["rtac_gs"]["noise"] == "both" and isinstance(view["designs"]["rtac_gs"], dict)


def test_config_sections_with_wildcards_and_missing_paths(config):
    sections = config_sections(config, "designs/{design}/synthesis", "numerics/random_seed")
    assert callable(sections)
    assert sections(_Wildcards(design="missile_gs")) == {
        "designs/missile_gs/synthesis": {"frequency_scale": 100.0}, "numerics/random_seed": 20021}
    with pytest.raises(ConfigError, match="no section 'designs/nope' \\(looking up 'designs/nope/weights'\\)"):
        lookup(config, "designs/nope/weights")


class _Wildcards(dict):
    """Snakemake passes wildcards as a named list with ``items()``."""


@pytest.mark.parametrize("module, design", [(manipulator, "manip_hinf"), (manipulator, "manip_lpv"),
                                            (manipulator, "manip_lpv_exact"), (rtac, "rtac_hinf"), (rtac, "rtac_gs"),
                                            (missile, "missile_gs"), (missile, "missile_poly")])
def test_case_sections_are_what_the_builders_read(config, module, design):
    """Each case's SECTIONS (what its plant rule declares) suffice to build the problem from a config view."""
    view = declared_config(config_sections(config, *module.SECTIONS[design]), rule=f"{design}_plant")
    problem = module.problem(view, design)
    assert problem.design == design and problem.method == config["designs"][design]["method"]
    assert (problem.nmeas, problem.ncon) == {"manip_hinf": (2, 2), "manip_lpv": (4, 2), "manip_lpv_exact": (4, 2),
                                             "rtac_hinf": (2, 1), "rtac_gs": (2, 1), "missile_gs": (2, 1),
                                             "missile_poly": (2, 1)}[design]


def test_library_sources_follow_imports_transitively():
    poly = library_sources(SCRIPTS / "polytopic_synthesis.py")
    assert all("src/lmicontrol/" in path for path in poly) and poly == sorted(poly)
    names = {path.split("src/lmicontrol/")[1] for path in poly}
    # direct import, its relative imports (hinf_lmi), package __init__s, and what io imports lazily
    assert {"synthesis/polytopic.py", "synthesis/hinf_lmi.py", "synthesis/__init__.py", "__init__.py",
            "io.py", "controllers.py", "lft.py", "analysis/verify.py"} <= names
    # Figure B.1 imports no kernel and no typed I/O: editing them reruns nothing of it
    b1 = {path.split("src/lmicontrol/")[1] for path in library_sources(SCRIPTS / "figB_1.py")}
    assert b1 == {"__init__.py", "errors.py", "files.py", "pipeline.py", "plotting.py", "reproducibility.py"}
    assert not any("synthesis" in p for p in library_sources(SCRIPTS / "manipulator_determinant.py"))
    # the manipulator H-infinity plant does not depend on the mu kernels (cases.manipulator_mu is apart)
    hinf_plant = {path.split("src/lmicontrol/")[1] for path in library_sources(SCRIPTS / "manip_hinf_plant.py")}
    assert "cases/manipulator.py" in hinf_plant and "analysis/mu.py" not in hinf_plant
    assert "cases/rtac.py" not in hinf_plant


def test_library_sources_sees_lazy_and_relative_imports(tmp_path):
    script = tmp_path / "s.py"
    script.write_text("def f():\n    from lmicontrol.cases import rtac\n")
    got = {path.split("src/lmicontrol/")[1] for path in library_sources(script)}
    assert {"cases/__init__.py", "cases/rtac.py", "interconnect.py", "lft.py", "lpv_plants.py", "models/rtac.py",
            "__init__.py"} <= got
    assert "cases/missile.py" not in got


class _Rule:
    """The attributes of a Snakemake rule that check_library_inputs reads."""

    def __init__(self, name, script, inputs):
        self.name, self.script, self.input = name, script, inputs
        self.snakefile = str(REPO / "workflow" / "rules" / "x.smk")


def test_check_library_inputs_names_the_rule_that_forgets_them():
    needed = library_sources(REPO / "workflow" / "scripts" / "summary.py")
    check_library_inputs([_Rule("summary", "../scripts/summary.py", list(needed) + ["results/a.json"])])
    with pytest.raises(ConfigError, match="summary"):
        check_library_inputs([_Rule("summary", "../scripts/summary.py", ["results/a.json"])])


def test_registry_patterns(config, repo_root):
    from lmicontrol.pipeline import load_figure_registry
    figures = load_figure_registry(repo_root / "config" / "figures.yaml")
    assert figures_drawn_by(figures, "plot_manip_lpv") == "fig5_25|fig5_26"
    assert figures_drawn_by(figures, "no_such_rule") == "(?!)"
    assert designs_with_method(config, "lft") == "rtac_gs|missile_gs"
    assert designs_with_method(config, "polytopic") == "manip_lpv|manip_lpv_exact|missile_poly"


def test_scripts_read_config_and_controllers_only_through_the_library():
    """No script reads snakemake.config (only its declared sections) or parses a stored file's JSON by hand."""
    for script in sorted(SCRIPTS.glob("*.py")):
        text = script.read_text()
        assert "snakemake.config" not in text, script.name
        assert "json.loads" not in text and "import json" not in text, script.name
        if script.name not in ("unknown_figure.py",):
            assert "setup_script(snakemake)" in text, script.name


def test_chunks_split_a_sweep_in_order_and_reject_a_bad_size():
    values = [f"{v:+08.3f}" for v in range(-84, 85, 4)]               # the 43 angles of Figure 6.7
    parts = chunks(values, 6)
    assert list(parts) == [f"{i:02d}" for i in range(8)]
    assert [len(p) for p in parts.values()] == [6] * 7 + [1]
    assert [v for p in parts.values() for v in p] == values
    assert chunks(values, 100) == {"00": values}
    with pytest.raises(ConfigError, match="positive integer"):
        chunks(values, 0)


def test_on_fresh_thread_returns_the_result_and_reraises_in_the_caller():
    import threading
    from lmicontrol.reproducibility import on_fresh_thread
    caller = threading.get_ident()
    assert on_fresh_thread(lambda a, b=0: (a + b, threading.get_ident() != caller), 2, b=3) == (5, True)

    def fail():
        raise ConfigError("bad value")
    with pytest.raises(ConfigError, match="bad value"):
        on_fresh_thread(fail)
