"""Every notebook in notebooks/ runs top to bottom, on a kernel of this interpreter.

The notebooks gate their long parts on ``DRAKE_NAV_TESTING`` (as RussTedrake/underactuated
gates on its test flag), which this test sets.
"""

import json
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).parents[1] / "notebooks").glob("*.ipynb"))
KERNEL = "drake_nav_test"


def test_the_tutorials_are_there_and_small():
    """The tutorials ship, committed without large outputs (no embedded replays: the
    test runs them; a replay is about 2.5 MB)."""
    assert {"quick_start", "paper_experiments", "build_your_own_site"} <= {
        path.stem for path in NOTEBOOKS}
    for path in NOTEBOOKS:
        assert path.stat().st_size < 200_000, f"{path.name}: clear its outputs"


@pytest.fixture
def kernel_of_this_interpreter(tmp_path, monkeypatch):
    """A kernelspec that runs ipykernel on ``sys.executable`` (the venv's python): the
    one ipykernel installs runs whatever ``python`` is first on PATH."""
    spec = tmp_path / "jupyter" / "kernels" / KERNEL
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "drake_nav tests", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path / "jupyter"))
    monkeypatch.setenv("DRAKE_NAV_TESTING", "1")
    return KERNEL


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs_top_to_bottom(path, kernel_of_this_interpreter, tmp_path):
    notebook = nbformat.read(path, as_version=4)
    work = tmp_path / "work"  # the notebook's files (results/...) go here
    work.mkdir()
    NotebookClient(notebook, timeout=600, kernel_name=kernel_of_this_interpreter,
                   resources={"metadata": {"path": str(work)}}).execute()
    errors = [o for cell in notebook.cells if cell.cell_type == "code"
              for o in cell.get("outputs", []) if o.get("output_type") == "error"]
    assert not errors
