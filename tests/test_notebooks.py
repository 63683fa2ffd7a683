"""Every notebook in examples/ runs headless, cell by cell, in a Jupyter kernel (nbclient; kernel
``python3``: the Python running the tests, with this checkout's code), and is committed without outputs."""

import os

import pytest

from conftest import ROOT
from simulators import require_ngspice

NOTEBOOKS = sorted((ROOT / "examples").glob("*.ipynb"))


def test_the_tour_is_there_and_every_notebook_is_stored_without_outputs():
    nbformat = pytest.importorskip("nbformat")
    assert "notebook_tour.ipynb" in {p.name for p in NOTEBOOKS}
    for path in NOTEBOOKS:
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
        code = [c for c in nb.cells if c.cell_type == "code"]
        assert code, path.name
        assert all(c.outputs == [] and c.execution_count is None for c in code), f"{path.name} holds outputs"
        assert nb.metadata.kernelspec.name == "python3"


@pytest.mark.simulator
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_notebook_runs(path, tmp_path):
    """A cell that raises fails the test (nbclient's CellExecutionError names the cell and its traceback)."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    require_ngspice()
    nb = nbformat.read(path, as_version=4)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")])))
    env.pop("MPLBACKEND", None)  # the kernel's inline backend: a figure becomes an image output
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}})
    client.execute(env=env, cwd=str(tmp_path))  # in its own folder: nothing is written into the repository
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
    assert not errors
    assert all(c.execution_count for c in nb.cells if c.cell_type == "code")
    if path.name == "notebook_tour.ipynb":  # its views are HTML, its figure an image
        kinds = [set(o.get("data", {})) for c in nb.cells if c.cell_type == "code" for o in c.outputs]
        assert sum("text/html" in k for k in kinds) >= 5 and any("image/png" in k for k in kinds)
        # the interactive page as a live Panel view, moved by a cell: a faster heart, a higher systole
        assert any("application/vnd.holoviews_exec.v0+json" in k for k in kinds)
        moved = [o["text"] for c in nb.cells if c.cell_type == "code" for o in c.outputs
                 if o.output_type == "stream" and " mmHg at " in o.get("text", "")]
        before, after = (float(x) for x in moved[0].split(" mmHg at ")[0].split(" -> "))
        assert after > before + 1, moved
