"""Reading the CSV tables that the figure builders write (shared by the figure tests)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def read_csv(path: Path) -> tuple[list[str], dict[str, np.ndarray]]:
    """Header comment lines and the columns of a figure CSV."""
    lines = path.read_text(encoding="utf-8").splitlines()
    header = [line for line in lines if line.startswith("#")]
    body = [line for line in lines if line and not line.startswith("#")]
    names = body[0].split(",")
    data = np.array([[float(v) for v in line.split(",")] for line in body[1:]], dtype=float)
    assert data.ndim == 2 and data.shape[1] == len(names)
    return header, {n: data[:, i] for i, n in enumerate(names)}


def sample(n: int, k: int = 7) -> np.ndarray:
    """``k`` row indices spread over ``n`` rows, both ends included."""
    return np.unique(np.linspace(0, n - 1, min(k, n)).astype(int))


def select(cols: dict[str, np.ndarray], **where: float) -> dict[str, np.ndarray]:
    """The rows whose columns equal the given values."""
    mask = np.ones(next(iter(cols.values())).size, dtype=bool)
    for name, value in where.items():
        mask &= cols[name] == value
    return {k: v[mask] for k, v in cols.items()}
