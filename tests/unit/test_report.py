"""The reproduction report (lmicontrol.report): comparisons, bounds, missing designs, bad entries."""
import pytest

from lmicontrol.config import load_yaml
from lmicontrol.errors import ConfigError
from lmicontrol.pipeline import load_figure_registry
from lmicontrol.report import comparison_rows, lookup, reproduction_report

THESIS = {
    "d1": {"gamma": {"value": 2.0, "section": "9.9", "quantity": "γ", "summary": "d1.gamma"},
           "peak": {"value": 10.0, "section": "9.9", "kind": "upper_bound", "unit": "deg", "summary": "d1.sim.peak"}},
    "d2": {"order": {"value": 36, "section": "9.8", "quantity": "order"}},
}
SUMMARY = {"d1": {"gamma": 2.2, "sim": {"peak": 12.5}}}
FIGURES = {"fig9_1": {"number": "9.1", "kind": "computed", "status": "implemented", "caption": "A | B"},
           "fig9_2": {"number": "9.2", "kind": "diagram", "status": "planned", "caption": "C"}}


def test_lookup_follows_dotted_paths():
    assert lookup(SUMMARY, "d1.sim.peak") == 12.5
    assert lookup(SUMMARY, "d1.missing") is None and lookup(SUMMARY, "d1.gamma.deeper") is None


def test_rows_compare_values_and_bounds():
    rows = {(r["design"], r["name"]): r for r in comparison_rows(SUMMARY, THESIS)}
    assert rows["d1", "gamma"]["difference"] == "+10.00 %" and rows["d1", "gamma"]["status"] == "differs"
    assert rows["d1", "peak"]["status"] == "exceeds the bound" and rows["d1", "peak"]["difference"] == "+2.5"
    assert rows["d2", "order"]["status"] == "not built yet" and rows["d2", "order"]["reproduced"] is None
    close = comparison_rows({"d1": {"gamma": 2.05, "sim": {"peak": 9.0}}}, THESIS)
    assert [r["status"] for r in close] == ["within 5 %", "meets the bound", "not built yet"]


def test_report_lists_numbers_and_figures():
    text = reproduction_report(SUMMARY, THESIS, FIGURES)
    assert "| γ | 2 | 2.2 | +10.00 % | differs | 9.9 |  |" in text
    assert "| d1 peak | ≤ 10 deg | 12.5 deg | +2.5 | exceeds the bound |" in text
    assert "1 of the 2 figures" in text
    assert "| [9.1](../figures/fig9_1.png) | A \\| B | computed | built |" in text
    assert "| 9.2 | C | diagram | not built yet |" in text


@pytest.mark.parametrize("entry, message", [({"section": "1"}, "needs at least"),
                                            ({"value": "x", "section": "1"}, "is not a number"),
                                            ({"value": 1, "section": "1", "kind": "about"}, "kind 'about'")])
def test_bad_thesis_entries_are_named(entry, message):
    with pytest.raises(ConfigError, match=message) as info:
        comparison_rows({}, {"d": {"q": entry}})
    assert "d/q" in str(info.value)


def test_project_thesis_values_are_well_formed(repo_root):
    thesis = load_yaml(repo_root / "config" / "thesis_values.yaml")
    rows = comparison_rows({}, thesis)
    assert len(rows) >= 18 and all(r["section"] for r in rows)
    figures = load_figure_registry(repo_root / "config" / "figures.yaml")
    assert len(figures) == 49
