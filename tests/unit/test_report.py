"""The reproduction report (lmicontrol.report): comparisons, bounds, missing designs, bad entries,
the report categories and labels of the figures, and the registry's captions."""
import re

import pytest

from html_tables import TableRows
from lmicontrol.config import load_yaml
from lmicontrol.errors import ConfigError
from lmicontrol.pipeline import load_figure_registry
from lmicontrol.report import (BEYOND_THE_THESIS, comparison_rows, figure_chapter, figure_labels, lookup,
                               reproduction_report, reproduction_table_html)

THESIS = {
    "d1": {"gamma": {"value": 2.0, "section": "9.9", "quantity": "γ", "summary": "d1.gamma", "assumption": 7},
           "peak": {"value": 10.0, "section": "9.9", "kind": "upper_bound", "unit": "deg", "summary": "d1.sim.peak",
                    "note": "assumptions 3, 4: a <b> & c"}},
    "d2": {"order": {"value": 36, "section": "9.8", "quantity": "order"}},
}
SUMMARY = {"d1": {"gamma": 2.2, "sim": {"peak": 12.5}}}
FIGURES = {"fig5_1": {"number": "5.1", "kind": "computed", "status": "implemented", "caption": "A | B"},
           "fig5_2": {"number": "5.2", "kind": "diagram", "status": "planned", "caption": "C"},
           "figX_1": {"number": "X.1", "kind": "computed", "status": "implemented", "caption": "extra"}}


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


def test_rows_cite_assumptions_by_key_or_note():
    rows = {(r["design"], r["name"]): r for r in comparison_rows(SUMMARY, THESIS)}
    assert rows["d1", "gamma"]["assumptions"] == [7]
    assert rows["d1", "peak"]["assumptions"] == [3, 4]          # parsed from the note
    assert rows["d2", "order"]["assumptions"] == []
    listed = comparison_rows({}, {"d": {"q": {"value": 1, "section": "1", "assumption": [33, 35]}}})
    assert listed[0]["assumptions"] == [33, 35]


def test_report_lists_numbers_and_figures():
    text = reproduction_report(SUMMARY, THESIS, FIGURES)
    assert "| γ | 2 | 2.2 | +10.00 % | differs | item 7 | 9.9 |  |" in text
    assert "| d1 peak | ≤ 10 deg | 12.5 deg | +2.5 | exceeds the bound | item 3, item 4 | 9.9 |" in text
    assert "1 of the 2 figures of chapters 5–7 and Appendix B are built; 1 further figures go beyond the thesis." in text
    assert "### Chapter 5" in text and f"### {BEYOND_THE_THESIS}" in text
    assert "| [5.1](../figures/fig5_1.png) | A \\| B | computed | built | `snakemake -j2 fig5_1` |" in text
    assert "| 5.2 | C | diagram | not built yet | — |" in text


def test_html_table_has_a_row_per_thesis_value():
    page = reproduction_table_html(SUMMARY, THESIS, FIGURES)
    parser = TableRows("reproduction-table")
    parser.feed(page)
    assert len(parser.rows) == 3 and all(len(row) == 8 for row in parser.rows)
    assert parser.rows[0][:6] == ["γ", "2", "2.2", "+10.00 %", "differs", "item 7"]
    assert parser.rows[1][7] == "assumptions 3, 4: a <b> & c"      # escaped in the page, read back as text
    assert "a &lt;b&gt; &amp; c" in page and 'class="status-exceeds-the-bound"' in page
    assert parser.rows[2][2:5] == ["—", "—", "not built yet"]


def test_figure_chapters_and_labels():
    assert figure_chapter({"number": "5.13"}) == "Chapter 5"
    assert figure_chapter({"number": "B.1"}) == "Appendix B"
    assert figure_chapter({"number": "7.3"}) == "Chapter 7"
    assert figure_chapter({"number": "X.2"}) == figure_chapter({"number": "extra"}) == BEYOND_THE_THESIS
    assert figure_chapter({"number": "6.2", "chapter": "Beyond the thesis"}) == BEYOND_THE_THESIS
    labels = figure_labels("fig6_2", {"number": "6.2", "caption": "a {b}"})
    assert labels == {"figure": "6.\u20072", "caption": "a {{b}}", "rebuild": "snakemake -j2 fig6_2"}
    assert figure_labels("fig6_10", {"number": "6.10"})["figure"] == "6.10"
    assert figure_labels("figB_1", {"number": "B.1"})["figure"] == "B.\u20071"


def test_bad_assumption_reference_is_named():
    with pytest.raises(ConfigError, match="assumption 'x' is not an item number") as info:
        comparison_rows({}, {"d": {"q": {"value": 1, "section": "1", "assumption": "x"}}})
    assert "d/q" in str(info.value)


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
    thesis_figures = [tag for tag, fig in figures.items() if figure_chapter(fig) != BEYOND_THE_THESIS]
    assert len(thesis_figures) == 49


# Raw TeX that a reader would see verbatim in the report: backslash commands, $...$, sub/superscript groups.
_TEX = re.compile(r"[\\$]|[_^]\{|[{}]")


def test_registry_captions_render_as_text(repo_root):
    """Captions of config/figures.yaml are Unicode text (H∞, q₂ = 180°, W₁⁻¹), no raw TeX."""
    figures = load_figure_registry(repo_root / "config" / "figures.yaml")
    tex = {tag: fig["caption"] for tag, fig in figures.items() if _TEX.search(fig["caption"])}
    assert tex == {}
    assert figures["fig5_7"]["caption"].endswith("q₂ = 180° with H∞ Controller")
    assert figures["fig6_2"]["caption"] == "σ-plot of the mapping d → [θ z]ᵀ"
    assert _TEX.search(r"$q_2 = 180$") and _TEX.search(r"\mathcal{H}_∞") and _TEX.search("W_1^{-1}")


def test_every_difference_cites_an_assumption(repo_root):
    """Against the committed reference numbers, every row that differs from the thesis names the
    docs/assumptions.md item that explains it, and that item exists."""
    thesis = load_yaml(repo_root / "config" / "thesis_values.yaml")
    summary = load_yaml(repo_root / "tests" / "reference" / "summary.json")
    rows = comparison_rows(summary, thesis)
    unexplained = [r["quantity"] for r in rows
                   if r["status"] in ("differs", "exceeds the bound", "below the bound") and not r["assumptions"]]
    assert unexplained == []
    items = {int(n) for n in re.findall(r"^(\d+)\. \*\*", (repo_root / "docs" / "assumptions.md").read_text(),
                                        flags=re.M)}
    assert {n for r in rows for n in r["assumptions"]} <= items

