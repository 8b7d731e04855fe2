"""Outputs written whole or not at all: a run's files go into a temporary
folder beside the target, which replaces the target only when all are written."""
from __future__ import annotations

import csv
import json
import math
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np


@contextmanager
def atomic_directory(target: str | Path):
    """Yield a fresh temporary folder; on success it replaces ``target`` (an older
    ``target`` is removed), on any exception it is deleted and ``target`` is untouched."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.old-{os.getpid()}")
        os.replace(target, old)
    os.replace(tmp, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


def check_finite_columns(columns: dict) -> None:
    """Raise ValueError naming the first column with a NaN or infinite value."""
    for name, values in columns.items():
        arr = np.asarray(values, dtype=float)
        if not np.all(np.isfinite(arr)):
            i = int(np.flatnonzero(~np.isfinite(arr))[0])
            raise ValueError(f"column {name!r} has a non-finite value at row {i}: {arr[i]!r}")


def write_csv(path: Path, columns: dict) -> None:
    """Write equal-length columns (name -> sequence) as CSV with a header row."""
    names = list(columns)
    arrays = [np.asarray(columns[n], dtype=float) for n in names]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        for row in zip(*arrays):
            w.writerow([repr(float(v)) for v in row])


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"summary value {v!r} is not finite")
        return v
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def write_json(path: Path, data: dict) -> None:
    """Write a dict as indented JSON (NumPy scalars converted; NaN refused)."""
    Path(path).write_text(json.dumps(_jsonable(data), indent=2) + "\n")
