"""examples/robustness.ipynb runs from top to bottom (nbclient), so it cannot rot."""

import nbformat
from nbclient import NotebookClient

from conftest import ROOT


def test_the_robustness_notebook_runs():
    path = ROOT / "examples" / "robustness.ipynb"
    notebook = nbformat.read(path, as_version=4)
    NotebookClient(
        notebook,
        timeout=300,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
    ).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 2  # the pass/fail map and the error against the parameters
    printed = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    assert "of 64 runs pass" in printed
