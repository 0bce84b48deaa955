"""examples/tour.ipynb: stored without outputs, and run from top to bottom with no error.

The notebook runs in the venv's own kernel (ipykernel, from the lock) with its
transport encrypted, in an empty folder that it leaves empty.
"""

from __future__ import annotations

import io
import re
import sys
from base64 import b64decode
from pathlib import Path
from typing import Any

import pytest

nbformat = pytest.importorskip("nbformat", reason="nbformat comes with the lock (the test extra)")
nbclient = pytest.importorskip("nbclient", reason="nbclient comes with the lock (the test extra)")

NOTEBOOK = Path(__file__).resolve().parent.parent / "examples" / "tour.ipynb"

CHECK = "import os, sys\nprint(sys.prefix)\nprint(folder.exists())\nprint(sorted(os.listdir()))"
"""A cell the test adds at the end: the kernel's environment, and what the tour left."""


def _code_cells(notebook: Any) -> list[Any]:
    return [cell for cell in notebook.cells if cell.cell_type == "code"]


def _text(cell: Any) -> str:
    return "".join(output.get("text", "") for output in cell.outputs)


def test_the_tour_is_stored_without_outputs() -> None:
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(notebook)
    assert notebook.metadata.kernelspec.name == "python3"
    for cell in _code_cells(notebook):
        assert cell.outputs == [] and cell.execution_count is None


@pytest.fixture(scope="module")
def executed(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """The tour after a run, with :data:`CHECK` as its last cell."""
    from traitlets.config import Config

    notebook = nbformat.read(NOTEBOOK, as_version=4)
    notebook.cells.append(nbformat.v4.new_code_cell(CHECK))
    folder = tmp_path_factory.mktemp("tour")
    client = nbclient.NotebookClient(
        notebook,
        timeout=120,
        kernel_name="python3",
        resources={"metadata": {"path": str(folder)}},
        config=Config({"KernelManager": {"transport_encryption": "required"}}),
    )
    client.execute()  # a cell that raises fails here, naming the cell and its error
    return notebook


def test_the_tour_runs_in_the_venvs_kernel_and_leaves_nothing(executed: Any) -> None:
    prefix, folder_exists, listed = _text(_code_cells(executed)[-1]).splitlines()
    assert prefix == sys.prefix  # the venv's python3 kernel, not one of the system's
    assert folder_exists == "False"  # its temporary folder removed
    assert listed == "[]"  # nothing written where it ran


def test_the_tour_shows_the_path_and_the_attention_inline(executed: Any) -> None:
    from PIL import Image

    pictures = [
        output.data["image/png"]
        for cell in _code_cells(executed)
        for output in cell.outputs
        if output.output_type == "display_data" and "image/png" in output.data
    ]
    assert len(pictures) == 2
    for picture in pictures:
        width, height = Image.open(io.BytesIO(b64decode(picture))).size
        assert width > 500 and height > 300


def test_the_tour_trains_runs_and_compares(executed: Any) -> None:
    printed = "\n".join(_text(cell) for cell in _code_cells(executed))
    assert "11 value maps: goto_A, goto_B, goto_C" in printed
    for goal in ("goto_A", "goto_B", "goto_C"):
        success = re.search(rf"{goal}: greedy success ([0-9.]+)", printed)
        assert success is not None and 0.9 <= float(success[1]) <= 1.0  # 1M updates
    assert re.search(r"^\s+deliveries: 10$", printed, re.M)
    rows = re.findall(r"^\s*(attention|top_q)\s+([0-9.]+)\s+(\d+)\s+([0-9.]+)$", printed, re.M)
    assert [row[0] for row in rows] == ["attention", "top_q"]
    for _, deliveries, steps, collisions in rows:
        assert 0 <= float(deliveries) <= 10 and int(steps) > 0 and float(collisions) >= 0
