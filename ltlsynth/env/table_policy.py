"""A policy that is a table: (grid cell, automaton state) -> heading and ε-choice.

The dynamic programme's optimal policy (``ltlsynth.env.bound``) in the form ``evaluate`` and
``render`` roll out: ``actions(obs, q)`` and ``epsilon_choices(obs, q)`` as ``GreedyPolicy``
has them. It is stored as plain arrays in an ``.npz`` file (no pickled code), loaded with
``allow_pickle=False``.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ltlsynth.errors import CheckpointError

__all__ = ["TablePolicy"]

_FIELDS = ("headings", "heading", "epsilon", "factor", "size_m", "pixels")


@dataclass(frozen=True, eq=False)
class TablePolicy:
    """``heading[q, r, c]`` indexes ``headings`` ((sin θ, cos θ) rows), ``epsilon[q, r, c]`` is
    0 (move) or k (the k-th ε-edge); cells are ``factor`` × ``factor`` pixels of a map of
    ``pixels`` = (rows, cols) covering ``size_m`` = (width, height) metres."""

    headings: np.ndarray
    heading: np.ndarray
    epsilon: np.ndarray
    factor: int
    size_m: tuple[float, float]
    pixels: tuple[int, int]

    def cells(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(row, column) cells of observations (x, y scaled to [-1, 1]) by the map's pixel rule."""
        rows, cols = self.pixels
        u = (np.asarray(obs, np.float64)[:, :2] + 1.0) / 2.0
        col = np.clip(np.floor(u[:, 0] * cols), 0, cols - 1).astype(np.intp) // self.factor
        row = np.clip(np.floor(u[:, 1] * rows), 0, rows - 1).astype(np.intp) // self.factor
        return row, col

    def actions(self, obs: np.ndarray, q: np.ndarray) -> np.ndarray:
        """The table's (sin, cos) heading for every rover, float32 [N, 2]."""
        row, col = self.cells(obs)
        return self.headings[self.heading[np.asarray(q), row, col]].astype(np.float32)

    def epsilon_choices(self, obs: np.ndarray, q: np.ndarray) -> np.ndarray | None:
        """The table's ε-choice per rover (0 = move), or None when the automaton has no ε-edge."""
        if not self.epsilon.any():
            return None
        row, col = self.cells(obs)
        return self.epsilon[np.asarray(q), row, col].astype(np.int64)

    def to_bytes(self) -> bytes:
        """The arrays as the contents of an .npz file (the caller writes it atomically)."""
        buf = io.BytesIO()
        np.savez_compressed(
            buf,
            headings=self.headings,
            heading=self.heading,
            epsilon=self.epsilon,
            factor=np.int64(self.factor),
            size_m=np.array(self.size_m),
            pixels=np.array(self.pixels),
        )
        return buf.getvalue()

    @classmethod
    def load(cls, path: Path) -> TablePolicy:
        """Read a table written from ``to_bytes``; CheckpointError when missing or malformed."""
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {name: data[name] for name in _FIELDS}
        except (OSError, KeyError, ValueError) as exc:
            raise CheckpointError(f"{path}: not a table policy ({exc})") from None
        rows, cols = (int(v) for v in arrays["pixels"])
        width, height = (float(v) for v in arrays["size_m"])
        return cls(
            headings=arrays["headings"],
            heading=arrays["heading"],
            epsilon=arrays["epsilon"],
            factor=int(arrays["factor"]),
            size_m=(width, height),
            pixels=(rows, cols),
        )
