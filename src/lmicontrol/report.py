"""The reproduction report: thesis values next to the reproduced ones, and the figure list.

:func:`reproduction_report` renders ``results/reproduction_report.md`` and
:func:`reproduction_table_html` the table shown in Snakemake's HTML report
(``snakemake --report``) from three inputs of the pipeline -- the gathered
``results/summary.json``, the thesis's headline numbers in
``config/thesis_values.yaml`` (references only) and the figure registry
``config/figures.yaml`` -- so that every number in the report is either
computed by the pipeline or quoted from the thesis with its section.  No
timestamps: two runs give the same files.

:func:`figure_chapter` and :func:`figure_labels` give each figure of the
registry its report category (chapter 5, 6, 7, Appendix B or beyond the
thesis), number, caption and the command that rebuilds it.
"""
from __future__ import annotations

import html
import math
import re
from pathlib import Path
from typing import Any

from .errors import ConfigError

__all__ = ["CHAPTERS", "BEYOND_THE_THESIS", "FIGURE_SPACE", "figure_chapter", "rebuild_command", "figure_labels",
           "figure_report", "lookup",
           "comparison_rows", "reproduction_report", "reproduction_table_html"]

_KINDS = ("value", "upper_bound", "lower_bound")

#: Report categories of the thesis's figures, by the chapter part of the figure number.
CHAPTERS = {"5": "Chapter 5", "6": "Chapter 6", "7": "Chapter 7", "B": "Appendix B"}
#: Report category of the figures that are not in the thesis (extras of this project).
BEYOND_THE_THESIS = "Beyond the thesis"
#: A pointer into docs/assumptions.md in a free-text note ("assumptions 23", "assumptions 33, 35").
_NOTE_ITEMS = re.compile(r"assumptions?\s+(\d+(?:\s*(?:,|and)\s*\d+)*)")


# ----------------------------------------------------------------------------- figure registry
def figure_chapter(figure: dict) -> str:
    """Report category of a figure-registry entry (``config/figures.yaml``).

    An explicit ``chapter`` key wins; otherwise the chapter part of ``number``
    (``'6.2'`` -> ``'Chapter 6'``, ``'B.1'`` -> ``'Appendix B'``); a figure whose
    number is not one of the thesis's chapters 5-7 or Appendix B is
    ``'Beyond the thesis'``.
    """
    if figure.get("chapter"):
        return str(figure["chapter"])
    head, dot, _ = str(figure.get("number", "")).partition(".")
    return CHAPTERS.get(head, BEYOND_THE_THESIS) if dot else BEYOND_THE_THESIS


def rebuild_command(tag: str) -> str:
    """The command that rebuilds one figure and only what it needs (a target of ``workflow/rules/targets.smk``)."""
    return f"snakemake -j2 {tag}"


#: Pads a one-digit figure number in the report's lists ("6.2" -> "6. 2", a FIGURE SPACE U+2007):
#: the report sorts its rows as strings, and this keeps 6.2 before 6.10.
FIGURE_SPACE = "\u2007"


def figure_labels(tag: str, figure: dict) -> dict:
    """Labels of a figure in Snakemake's report: number, caption and the command that rebuilds it.

    A one-digit number after the dot is padded with :data:`FIGURE_SPACE` (the report sorts the
    rows as strings); braces are doubled (Snakemake expands wildcards in label values).
    """
    def text(value) -> str:
        return str(value).replace("{", "{{").replace("}", "}}")
    number = str(figure.get("number", tag))
    head, dot, minor = number.partition(".")
    if dot and len(minor) == 1:
        number = f"{head}.{FIGURE_SPACE}{minor}"
    return {"figure": text(number), "caption": text(figure.get("caption", "")), "rebuild": rebuild_command(tag)}


def figure_report(report, figures: dict, caption: str, path: str):
    """A figure's PNG output marked for Snakemake's HTML report (``snakemake --report``).

    ``report`` is Snakemake's ``report`` flag function, ``figures`` the registry, ``caption`` the
    path of the caption template (``workflow/report/figure.rst``) and ``path`` the output
    (``"figures/{fig}.png"`` or ``"figures/fig6_2.png"``).  The category (:func:`figure_chapter`),
    the subcategory (computed figures or block diagrams) and the labels (:func:`figure_labels`) are
    functions of the job's wildcards, looked up in the registry when the report is made: they are
    no rerun trigger, so a caption edit reruns nothing.  (Imported by the Snakefile only, so that
    this module is no input of the jobs.)
    """
    def entry(wildcards):
        tag = Path(path.format(**dict(wildcards.items()))).stem
        return tag, figures[tag]

    return report(path, caption=caption,
                  category=lambda wildcards: figure_chapter(entry(wildcards)[1]),
                  subcategory=lambda wildcards: ("Block diagrams" if entry(wildcards)[1]["kind"] == "diagram"
                                                 else "Computed figures"),
                  labels=lambda wildcards: figure_labels(*entry(wildcards)))


def _thesis_figures(figures: dict) -> dict:
    return {tag: fig for tag, fig in figures.items() if figure_chapter(fig) != BEYOND_THE_THESIS}


def lookup(summary: dict, path: str) -> Any:
    """Value at the dotted ``path`` of the nested ``summary`` dict (``None`` if absent)."""
    node: Any = summary
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            return None
        node = node[key]
    return node


def _check_entry(design: str, name: str, entry: dict) -> None:
    where = f"config/thesis_values.yaml: {design}/{name}"
    if not isinstance(entry, dict) or "value" not in entry or "section" not in entry:
        raise ConfigError(f"{where} needs at least 'value' and 'section' (the thesis number and where it is stated)")
    if not isinstance(entry["value"], (int, float)) or isinstance(entry["value"], bool):
        raise ConfigError(f"{where}: value {entry['value']!r} is not a number")
    if entry.get("kind", "value") not in _KINDS:
        raise ConfigError(f"{where}: kind {entry['kind']!r} is not one of {', '.join(_KINDS)}")
    items = entry.get("assumption")
    if items is not None and not all(isinstance(n, int) and not isinstance(n, bool) and n > 0
                                     for n in (items if isinstance(items, list) else [items])):
        raise ConfigError(f"{where}: assumption {items!r} is not an item number (or a list of them) of "
                          "docs/assumptions.md")


def _format(x: float) -> str:
    if isinstance(x, bool):
        return str(x)
    if isinstance(x, int):
        return str(x)
    return f"{x:.5g}"


def _assumption_items(entry: dict) -> list[int]:
    """The docs/assumptions.md items an entry cites: its ``assumption`` key (a number or a list),
    else the ``assumptions N`` pointers of its ``note``."""
    items = entry.get("assumption")
    if items is None:
        found = _NOTE_ITEMS.findall(str(entry.get("note", "")))
        return [int(n) for group in found for n in re.findall(r"\d+", group)]
    return [int(n) for n in (items if isinstance(items, (list, tuple)) else [items])]


def comparison_rows(summary: dict, thesis_values: dict) -> list[dict]:
    """One row per thesis value: quantity, thesis, reproduced, difference, status and explanation.

    ``status`` is ``"not built yet"`` when the entry has no ``summary`` path or
    the summary lacks it; for ``kind: value`` the relative difference is
    reported; for bounds whether the reproduced number respects the stated bound.
    ``assumptions`` lists the items of ``docs/assumptions.md`` the entry cites
    (its ``assumption`` key, or ``assumptions N`` in its ``note``).
    """
    rows = []
    for design, entries in thesis_values.items():
        for name, entry in entries.items():
            _check_entry(design, name, entry)
            kind = entry.get("kind", "value")
            thesis = entry["value"]
            path = entry.get("summary")
            got = lookup(summary, path) if path else None
            row = dict(design=design, name=name, quantity=entry.get("quantity", f"{design} {name}"),
                       unit=entry.get("unit", ""), section=entry["section"], note=entry.get("note", ""),
                       thesis=thesis, kind=kind, reproduced=got, difference="", status="not built yet",
                       assumptions=_assumption_items(entry))
            if isinstance(got, (int, float)) and not isinstance(got, bool) and math.isfinite(got):
                if kind == "value":
                    rel = (got - thesis) / abs(thesis) if thesis else float("nan")
                    row["difference"] = f"{100 * rel:+.2f} %"
                    row["status"] = "within 5 %" if abs(rel) <= 0.05 else "differs"
                elif kind == "upper_bound":
                    row["difference"] = f"{got - thesis:+.3g}"
                    row["status"] = "meets the bound" if got <= thesis else "exceeds the bound"
                else:
                    row["difference"] = f"{got - thesis:+.3g}"
                    row["status"] = "meets the bound" if got >= thesis else "below the bound"
            elif path and got is not None:
                row["status"] = f"no number ({got!r})"
            rows.append(row)
    return rows


def _explained_by(row: dict) -> str:
    return ", ".join(f"item {n}" for n in row["assumptions"])


_BOUND = {"value": "", "upper_bound": "≤ ", "lower_bound": "≥ "}


def _cells(row: dict) -> dict:
    """The displayed cells of one comparison row (shared by the Markdown and the HTML table)."""
    unit = f" {row['unit']}" if row["unit"] else ""
    return dict(quantity=row["quantity"], thesis=f"{_BOUND[row['kind']]}{_format(row['thesis'])}{unit}",
                reproduced="—" if row["reproduced"] is None else _format(row["reproduced"]) + unit,
                difference=row["difference"] or "—", status=row["status"], explained=_explained_by(row),
                section=row["section"], note=row["note"])


def _status_counts(rows: list[dict]) -> str:
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    return ", ".join(f"{k}: {v}" for k, v in sorted(counts.items()))


def _figure_count(figures: dict) -> str:
    thesis = _thesis_figures(figures)
    built = [t for t, f in thesis.items() if f.get("status") == "implemented"]
    text = f"{len(built)} of the {len(thesis)} figures of chapters 5–7 and Appendix B are built"
    extras = [t for t, f in figures.items() if t not in thesis and f.get("status") == "implemented"]
    return text + (f"; {len(extras)} further figures go beyond the thesis." if extras else ".")


def reproduction_report(summary: dict, thesis_values: dict, figures: dict, figure_dir: str = "../figures") -> str:
    """Markdown text of the reproduction report.

    Parameters
    ----------
    summary : dict
        ``results/summary.json``.
    thesis_values : dict
        ``config/thesis_values.yaml`` (design -> name -> entry).
    figures : dict
        The figure registry (tag -> ``number``, ``kind``, ``status``, ``caption``, optional ``chapter``).
    figure_dir : str
        Path of ``figures/`` relative to the report, for the links.
    """
    rows = comparison_rows(summary, thesis_values)
    lines = ["# Reproduction report", "",
             "Generated by the pipeline (`snakemake -j2`) from `results/summary.json`, the thesis's numbers in "
             "`config/thesis_values.yaml` (references only, with their sections) and the figure list "
             "`config/figures.yaml`.  Differences are explained in `docs/assumptions.md` (column "
             "\"explained by\").", "",
             "## Headline numbers", "",
             "| quantity | thesis | reproduced | difference | status | explained by | thesis section | note |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        c = _cells(r)
        lines.append(f"| {c['quantity']} | {c['thesis']} | {c['reproduced']} | {c['difference']} | {c['status']} | "
                     f"{c['explained'] or '—'} | {c['section']} | {c['note']} |")
    lines += ["", f"Status counts: {_status_counts(rows)}.", ""]
    lines += ["## Figures", "", _figure_count(figures), ""]
    chapters: dict[str, list[str]] = {}
    for tag, fig in figures.items():
        chapters.setdefault(figure_chapter(fig), []).append(tag)
    for chapter, tags in chapters.items():
        lines += [f"### {chapter}", "", "| figure | caption | kind | status | rebuild |", "| --- | --- | --- | --- | --- |"]
        for tag in tags:
            fig = figures[tag]
            built = fig.get("status") == "implemented"
            number = fig.get("number", tag)
            cell = f"[{number}]({figure_dir}/{tag}.png)" if built else number
            caption = str(fig.get("caption", "")).replace("|", "\\|")
            rebuild = f"`{rebuild_command(tag)}`" if built else "—"
            lines.append(f"| {cell} | {caption} | {fig.get('kind', '')} | {'built' if built else 'not built yet'} | "
                         f"{rebuild} |")
        lines.append("")
    return "\n".join(lines)


_HTML_STYLE = """body { font-family: sans-serif; margin: 1.5em; color: #1e293b; }
table { border-collapse: collapse; font-size: 0.9em; }
th, td { border: 1px solid #cbd5e1; padding: 0.3em 0.6em; text-align: left; vertical-align: top; }
th { background: #e2e8f0; }
td.status-differs, td.status-exceeds-the-bound, td.status-below-the-bound { color: #b91c1c; }
td.status-within-5, td.status-meets-the-bound { color: #15803d; }
td.status-not-built-yet { color: #64748b; }"""


def _status_class(status: str) -> str:
    return "status-" + re.sub(r"[^a-z0-9]+", "-", status.lower()).strip("-")


def reproduction_table_html(summary: dict, thesis_values: dict, figures: dict) -> str:
    """A standalone HTML page with the reproduction table, for Snakemake's report (``snakemake --report``).

    One row per entry of ``config/thesis_values.yaml``: quantity, thesis value,
    reproduced value, difference, status, the ``docs/assumptions.md`` items that
    explain a difference, the thesis section and the note (the rows of
    :func:`comparison_rows`); below it, the number of figures built.
    """
    rows = comparison_rows(summary, thesis_values)
    head = ["quantity", "thesis", "reproduced", "difference", "status", "explained by (docs/assumptions.md)",
            "thesis section", "note"]
    keys = ["quantity", "thesis", "reproduced", "difference", "status", "explained", "section", "note"]
    out = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
           "<title>Reproduction table</title>", f"<style>{_HTML_STYLE}</style>", "</head>", "<body>",
           "<h1>Reproduction table</h1>",
           "<p>Headline numbers of the thesis (<code>config/thesis_values.yaml</code>, references only) next to "
           "the reproduced ones (<code>results/summary.json</code>).  Differences are explained by the cited items "
           "of <code>docs/assumptions.md</code>.</p>",
           '<table id="reproduction-table">',
           "<thead><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr></thead>", "<tbody>"]
    for r in rows:
        c = _cells(r)
        cells = []
        for key in keys:
            attrs = f' class="{_status_class(c[key])}"' if key == "status" else ""
            cells.append(f"<td{attrs}>{html.escape(str(c[key]))}</td>")
        out.append(f'<tr data-entry="{html.escape(r["design"])}/{html.escape(r["name"])}">' + "".join(cells)
                   + "</tr>")
    out += ["</tbody>", "</table>", f"<p>Status counts: {html.escape(_status_counts(rows))}.</p>",
            f"<p>{html.escape(_figure_count(figures))}</p>", "</body>", "</html>"]
    return "\n".join(out) + "\n"
