"""The chapter notebooks (notebooks/chapter{5,6,7}.py, jupytext percent format) execute, so they
cannot rot: after the shared full run they show every built figure of their chapter and recheck the
stored designs; in a workspace where nothing is built they still run and say "not built yet".
Executed with `jupytext --execute` (nbconvert and ipykernel, pinned in requirements.lock) on copies."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from lmicontrol.report import figure_chapter
from snakemake_workspace import REPO, make_workspace

pytestmark = pytest.mark.slow

NOTEBOOKS = {"chapter5": ("Chapter 5", "Appendix B"), "chapter6": ("Chapter 6",), "chapter7": ("Chapter 7",)}


def execute(workspace: Path, name: str, out_dir: Path) -> dict:
    """Run ``notebooks/<name>.py`` of ``workspace`` with jupytext (kernel in the notebook's folder) and
    return the executed notebook (nbformat JSON)."""
    if not (workspace / "notebooks").is_dir():
        shutil.copytree(REPO / "notebooks", workspace / "notebooks",
                        ignore=shutil.ignore_patterns("__pycache__", "*.ipynb"))
    output = out_dir / f"{name}.ipynb"
    folder = workspace / "notebooks"
    proc = subprocess.run([sys.executable, "-m", "jupytext", "--to", "ipynb", "--execute", "--run-path", str(folder),
                           "--output", str(output),
                           str(workspace / "notebooks" / f"{name}.py")],
                          cwd=workspace, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, f"{name} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}"
    return json.loads(output.read_text(encoding="utf-8"))


def outputs(notebook: dict) -> list:
    return [out for cell in notebook["cells"] if cell["cell_type"] == "code" for out in cell.get("outputs", [])]


def text_of(notebook: dict) -> str:
    parts = []
    for out in outputs(notebook):
        if out["output_type"] == "stream":
            parts.append("".join(out["text"]))
        for mime in ("text/markdown", "text/plain"):
            if mime in out.get("data", {}):
                parts.append("".join(out["data"][mime]))
    return "\n".join(parts)


def registry():
    return yaml.safe_load((REPO / "config" / "figures.yaml").read_text(encoding="utf-8"))["figures"]


@pytest.mark.parametrize("name", sorted(NOTEBOOKS))
def test_notebook_after_the_full_run(built, tmp_path, name):
    notebook = execute(built, name, tmp_path)
    assert not [out for out in outputs(notebook) if out["output_type"] == "error"]
    figures = {tag: fig for tag, fig in registry().items() if figure_chapter(fig) in NOTEBOOKS[name]}
    built_tags = [tag for tag, fig in figures.items() if fig["status"] == "implemented"]
    images = [out for out in outputs(notebook) if "image/png" in out.get("data", {})]
    text = text_of(notebook)
    # one image per figure shown (the chapter's and the extras it picks), each under its title
    assert len(images) == text.count("  (`snakemake -j2 ") >= len(built_tags) > 0
    for tag in built_tags:
        assert f"**Figure {figures[tag]['number']}**: {figures[tag]['caption']}  (`snakemake -j2 {tag}`)" in text
    for tag, fig in figures.items():
        if fig["status"] != "implemented":
            assert f"**Figure {fig['number']}**: {fig['caption']} — *not built yet*" in text
    assert "recomputed here" in text or name == "chapter7"
    assert "inf" not in [word.strip(",") for word in text.split()], "a frozen closed loop is unstable"


def test_notebooks_run_before_anything_is_built(tmp_path):
    workspace = make_workspace(tmp_path / "empty", extra=["notebooks"])
    for name in sorted(NOTEBOOKS):
        notebook = execute(workspace, name, tmp_path)
        text = text_of(notebook)
        assert "not built yet" in text
        assert not [out for out in outputs(notebook) if "image/png" in out.get("data", {})]
