"""The notebooks are stored with their outputs (figures visible on a code host), and the
slow suite runs them from the package and checks that what is stored is what they make."""

import json
import re
from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).parent.parent / "notebooks").glob("*.ipynb"))

NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
TIMING = re.compile(r"[-+]?\d+(?:\.\d*)?\s*(?:s\b|ms\b|seconds?\b)|\[\s*\d+(?:\.\d*)?\s*s\]")


def _code_cells(cells: list) -> list:
    return [cell for cell in cells if cell["cell_type"] == "code"]


def _images(cell: dict) -> int:
    return sum("image/png" in output.get("data", {}) for output in cell.get("outputs", []))


def _printed_numbers(cell: dict) -> list[float]:
    """The numbers a cell printed, its timings left out (they are the machine's)."""
    text = ""
    for output in cell.get("outputs", []):
        if output.get("output_type") == "stream":
            text += "".join(output["text"])
        elif "text/plain" in output.get("data", {}) and "image/png" not in output["data"]:
            text += "".join(output["data"]["text/plain"])
    text = TIMING.sub(" ", text)
    return [float(token) for token in NUMBER.findall(text)]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_stored_with_their_outputs(path):
    cells = _code_cells(json.loads(path.read_text())["cells"])
    counts = [cell.get("execution_count") for cell in cells]
    assert counts == list(range(1, len(cells) + 1)), "run every cell once, in order, then store"
    for cell in cells:
        assert not any(o.get("output_type") == "error" for o in cell.get("outputs", []))
        source = "".join(cell["source"])
        if re.search(r"\bplot_\w+\(|plt\.subplots|plt\.figure", source):
            assert _images(cell) > 0, f"a figure cell is stored without its figure: {source[:80]}"


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_runs_and_makes_what_is_stored(path, tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    stored = _code_cells(json.loads(path.read_text())["cells"])
    notebook = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        notebook,
        timeout=1800,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()
    fresh = _code_cells(notebook.cells)
    errors = [o for cell in fresh for o in cell.get("outputs", []) if o["output_type"] == "error"]
    assert not errors
    for old, new in zip(stored, fresh, strict=True):
        source = "".join(new["source"])[:80]
        assert _images(new) == _images(old), f"stale figures in the cell {source!r}"
        old_numbers, new_numbers = _printed_numbers(old), _printed_numbers(new)
        assert len(new_numbers) == len(old_numbers), f"stale output in the cell {source!r}"
        assert new_numbers == pytest.approx(old_numbers, rel=1e-2, abs=1e-9), source
