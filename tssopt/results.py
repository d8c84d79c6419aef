"""Writing and reading result files: CSV tables (one column per named quantity) and JSON."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

__all__ = ["read_csv", "to_jsonable", "write_csv", "write_json"]


def write_csv(path: str | Path, columns: Mapping[str, np.ndarray]) -> Path:
    """Write equal-length columns as a CSV file with a header row; full double precision."""
    path = Path(path)
    names = list(columns)
    arrays = [np.asarray(columns[name], dtype=float).ravel() for name in names]
    lengths = {len(a) for a in arrays}
    if len(lengths) > 1:
        raise ValueError(f"columns have different lengths: {sorted(lengths)}")
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(names)
        for row in zip(*arrays, strict=True):
            writer.writerow([repr(float(v)) for v in row])
    return path


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Read a CSV written by :func:`write_csv` back into named columns."""
    with Path(path).open(newline="") as handle:
        reader = csv.reader(handle)
        names = next(reader)
        rows = [[float(v) for v in row] for row in reader]
    data = np.array(rows, dtype=float).reshape(-1, len(names))
    return {name: data[:, k] for k, name in enumerate(names)}


def to_jsonable(value):
    """Numpy scalars and arrays to plain Python; non-finite floats to None (valid JSON)."""
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, np.generic):
        return to_jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_json(path: str | Path, data: Mapping) -> Path:
    """Write a JSON document (indented, numpy-aware)."""
    path = Path(path)
    path.write_text(json.dumps(to_jsonable(data), indent=2) + "\n")
    return path
