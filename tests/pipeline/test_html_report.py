"""Snakemake's HTML report of a complete run, read as a reader would (issue 12).

`snakemake --report` on the shared full run: every built figure is in the report with its thesis
number, caption (Unicode, no raw TeX), chapter category and rebuild command, embedded byte for byte;
the reproduction table has a row for every headline number of config/thesis_values.yaml.  Headless
Chromium (Debian's `chromium`) then opens the report, clicks through to a figure and takes
screenshots; without Chromium that part is skipped with the reason.
"""
import base64
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml

from html_tables import TableRows

from lmicontrol.report import BEYOND_THE_THESIS, FIGURE_SPACE, comparison_rows, figure_chapter, rebuild_command
from snakemake_workspace import REPO, run_snakemake

pytestmark = pytest.mark.slow

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
NO_CHROMIUM = "headless Chromium is not installed (Debian package `chromium`: `make browser` installs it as root)"
RAW_TEX = re.compile(r"\\[a-zA-Z]+|\$|[_^]\{")


def embedded(page: str, name: str):
    """The JSON object a Snakemake report embeds as ``<script id="name"> var name = {...};``."""
    match = re.search(rf'<script id="{name}">\s*var {name} = (.*?);\s*</script>', page, flags=re.S)
    assert match, f"no embedded {name!r} in the report"
    return json.loads(match.group(1))


def decoded(data_uri: str) -> bytes:
    header, _, payload = data_uri.partition(",")
    assert header.endswith(";base64"), header
    return base64.b64decode(payload)


@pytest.fixture(scope="module")
def report(built, tmp_path_factory):
    """``(report HTML text, its path)`` for the shared full run (written outside the workspace)."""
    path = tmp_path_factory.mktemp("report") / "report.html"
    run_snakemake(built, "--report", str(path))
    return path.read_text(encoding="utf-8"), path


@pytest.fixture(scope="module")
def registry():
    return yaml.safe_load((REPO / "config" / "figures.yaml").read_text(encoding="utf-8"))["figures"]


def test_every_built_figure_is_in_the_report(built, report, registry):
    page, _ = report
    results, categories = embedded(page, "results"), embedded(page, "categories")
    built_tags = [tag for tag, fig in registry.items()
                  if fig["status"] == "implemented" and (built / "figures" / f"{tag}.png").is_file()]
    assert len(built_tags) >= 37
    for tag in built_tags:
        fig, key = registry[tag], f"figures/{tag}.png"
        assert key in results, f"{tag} is not in the report"
        entry = results[key]
        assert entry["labels"] == {"figure": fig["number"].replace(".", "." + FIGURE_SPACE)
                                   if len(fig["number"].partition(".")[2]) == 1 else fig["number"],
                                   "caption": fig["caption"], "rebuild": rebuild_command(tag)}
        subcategory = "Block diagrams" if fig["kind"] == "diagram" else "Computed figures"
        assert key in categories[figure_chapter(fig)][subcategory], tag
        # the caption shown under the figure: number, thesis caption, the command that rebuilds it
        shown = " ".join(re.sub(r"<[^>]+>", "", entry["caption"]).split())
        title = (f"{BEYOND_THE_THESIS} ({tag})" if figure_chapter(fig) == BEYOND_THE_THESIS
                 else f"Figure {fig['number']} ({figure_chapter(fig)})")
        assert f"{title}: {fig['caption']}" in shown, shown
        assert rebuild_command(tag) in shown
        assert decoded(entry["data_uri"]) == (built / "figures" / f"{tag}.png").read_bytes()
    planned = [tag for tag, fig in registry.items() if fig["status"] != "implemented"]
    assert not any(f"figures/{tag}.png" in results for tag in planned)


def test_captions_and_labels_render_as_text(report):
    """No raw TeX (``\\mathcal``, ``$q_2$``, ``W_1^{-1}``) anywhere a reader sees text."""
    page, _ = report
    results = embedded(page, "results")
    for key, entry in results.items():
        texts = [entry["caption"], *map(str, (entry["labels"] or {}).values())]
        assert not [t for t in texts if RAW_TEX.search(re.sub(r"<[^>]+>", "", t))], key
    assert "q₂ = 180° with H∞ Controller" in results["figures/fig5_7.png"]["labels"]["caption"]


def test_reproduction_table_has_a_row_per_headline_number(built, report):
    page, _ = report
    results, categories = embedded(page, "results"), embedded(page, "categories")
    key = "results/reproduction_report.html"
    assert key in sum(categories["Reproduction table"].values(), [])
    table = decoded(results[key]["data_uri"]).decode("utf-8")
    parser = TableRows("reproduction-table")
    parser.feed(table)
    thesis = yaml.safe_load((REPO / "config" / "thesis_values.yaml").read_text(encoding="utf-8"))
    summary = json.loads((built / "results" / "summary.json").read_text())
    rows = comparison_rows(summary, thesis)
    assert len(parser.rows) == len(rows) == sum(len(entries) for entries in thesis.values())
    for cells, row in zip(parser.rows, rows):
        assert cells[0] == row["quantity"] and cells[4] == row["status"]
        assert cells[5] == ", ".join(f"item {n}" for n in row["assumptions"])
    # a reproduced number is the summary's, a difference is explained by an item of docs/assumptions.md
    gamma = next(cells for cells in parser.rows if cells[0] == "RTAC H∞ γ")
    assert gamma[2] == f"{summary['rtac_hinf']['gamma']:.5g}"
    assert all(cells[5] for cells in parser.rows if cells[4] in ("differs", "exceeds the bound"))


def chromium(*args, timeout=180):
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--window-size=1400,1000",
           "--virtual-time-budget=8000", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def clicked_copy(path: Path, figure_key: str, category: str, subcategory: str) -> Path:
    """A copy of the report that, once loaded, does what a reader's clicks do: open ``category`` and
    ``subcategory`` in the menu and show the figure ``figure_key`` (the report's own ``app.setView``)."""
    script = f"""<script>
window.addEventListener("load", function () {{
  setTimeout(function () {{
    app.setView({{navbarMode: "subcategory", category: {json.dumps(category)},
                 subcategory: {json.dumps(subcategory)}}});
    setTimeout(function () {{
      app.setView({{content: "img", contentPath: results[{json.dumps(figure_key)}].data_uri,
                   resultPath: {json.dumps(figure_key)}}});
    }}, 500);
  }}, 500);
}});
</script>"""
    page = path.read_text(encoding="utf-8")
    end = page.rindex("</body>")                   # the page's own end: scripts embed "</body>" in strings
    page = page[:end] + script + page[end:]
    copy = path.with_name(f"clicked_{Path(figure_key).stem}.html")
    copy.write_text(page, encoding="utf-8")
    return copy


@pytest.mark.skipif(CHROMIUM is None, reason=NO_CHROMIUM)
def test_chromium_shows_the_figures(report, registry):
    _, path = report
    shots = path.parent
    proc = chromium(f"--screenshot={shots / 'landing.png'}", path.as_uri())
    assert (shots / "landing.png").is_file(), proc.stderr[-2000:]
    for tag in ("fig6_2", "fig5_7"):
        key = f"figures/{tag}.png"
        copy = clicked_copy(path, key, figure_chapter(registry[tag]), "Computed figures")
        dom = chromium("--dump-dom", copy.as_uri()).stdout
        # the figure is rendered as an image of the embedded PNG, next to the chapter's list of
        # figures with their numbers and captions as text
        assert re.search(rf'<img src="data:image/png;[^"]*filename={tag}\.png;base64,', dom), f"{tag}: no image"
        assert registry[tag]["caption"] in dom
        # the chapter's list is in the thesis's order (the report sorts labels with localeCompare)
        chapter = registry[tag]["number"].partition(".")[0]
        listed = [int(n) for n in re.findall(rf">{chapter}\.{FIGURE_SPACE}?(\d+)</td>", dom)]
        assert len(listed) >= 3 and listed == sorted(listed), listed
        shot = shots / f"{tag}.png"
        chromium(f"--screenshot={shot}", copy.as_uri())
        assert shot.is_file() and shot.stat().st_size > 20_000, f"{tag}: screenshot missing or blank"
    print(f"screenshots in {shots}")
