"""Run folders, atomic checkpoints and the append-only metrics file.

Layout of a run folder::

    RUN_DIR/
      spec.ltl           the mission as given
      ldba.hoa, ldba.svg the automaton (when ltlsynth.automata.hoa / dot are available)
      config.toml        the resolved DDPGConfig
      run.json           map path, env settings, algo, seed, module names
      metrics.csv        one row per logging interval (appended; never a half row)
      tensorboard/       the same rows as TensorBoard scalars (only if tensorboard is installed)
      checkpoints/last.pt   full training state (resume bit-for-bit)
      checkpoints/best.pt   deployed policy with the best rolling success rate
      eval.json          written by ``ltlsynth evaluate``
      bound.npz, .json   the ceiling's value table and numbers (``ltlsynth bound``,
                         ``evaluate --ceiling``; see ltlsynth.learn.ceiling), bound.png
      policy.npz         instead of checkpoints, in a folder of ``ltlsynth bound``: the DP's
                         table policy (run.json ``"policy": "table"``)

Every file that is replaced is written to a temporary file in the same folder and moved into
place with ``os.replace`` (atomic on POSIX), so a crash or a full disk never leaves a half
checkpoint; failures become ``CheckpointError`` with the reason.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import torch

from ltlsynth.errors import CheckpointError

__all__ = [
    "FORMAT",
    "MetricsLog",
    "RunDir",
    "atomic_write",
    "load_checkpoint",
    "save_checkpoint",
]

FORMAT = "ltlsynth-ddpg-1"
"""Tag stored in every checkpoint; a file without it is not one of ours."""


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path``: temp file, fsync, os.replace; CheckpointError on failure."""
    path = Path(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise CheckpointError(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def save_checkpoint(path: Path, payload: dict[str, Any]) -> None:
    """Serialise ``payload`` (tensors, numpy, plain data) atomically, tagged with FORMAT."""
    buf = io.BytesIO()
    torch.save({"format": FORMAT, **payload}, buf)
    atomic_write(path, buf.getvalue())


def load_checkpoint(path: Path, device: torch.device | str = "cpu") -> dict[str, Any]:
    """Read a checkpoint; CheckpointError when it is missing, unreadable or not ours."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint at {path}")
    try:
        data = torch.load(path, map_location=device, weights_only=False)
    except Exception as exc:
        raise CheckpointError(f"{path}: corrupt checkpoint ({type(exc).__name__}: {exc})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not an ltlsynth checkpoint (format tag missing)")
    return data


class RunDir:
    """Paths inside a run folder (see the module docstring)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    spec = property(lambda self: self.root / "spec.ltl")
    hoa = property(lambda self: self.root / "ldba.hoa")
    svg = property(lambda self: self.root / "ldba.svg")
    config = property(lambda self: self.root / "config.toml")
    info = property(lambda self: self.root / "run.json")
    metrics = property(lambda self: self.root / "metrics.csv")
    last = property(lambda self: self.root / "checkpoints" / "last.pt")
    best = property(lambda self: self.root / "checkpoints" / "best.pt")
    eval = property(lambda self: self.root / "eval.json")
    table = property(lambda self: self.root / "policy.npz")
    bound_values = property(lambda self: self.root / "bound.npz")
    bound_info = property(lambda self: self.root / "bound.json")
    bound_picture = property(lambda self: self.root / "bound.png")

    def write_text(self, path: Path, text: str) -> None:
        """Atomically write a text file of the run."""
        atomic_write(path, text.encode("utf-8"))

    def write_json(self, path: Path, data: Any) -> None:
        """Atomically write a JSON file of the run."""
        self.write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")

    def read_info(self) -> dict[str, Any]:
        """run.json; CheckpointError when the folder is not a run folder."""
        if not self.info.is_file():
            raise CheckpointError(f"{self.root}: not a run folder (no run.json)")
        try:
            return json.loads(self.info.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise CheckpointError(f"{self.info}: unreadable ({exc})") from None


class MetricsLog:
    """metrics.csv, appended one complete row at a time (one write + flush + fsync per row)."""

    def __init__(self, path: Path, columns: Sequence[str]) -> None:
        self.path, self.columns = Path(path), list(columns)
        if not self.path.exists() or self.path.stat().st_size == 0:
            self._write_all([])

    def rows(self) -> list[dict[str, str]]:
        """All complete rows written so far."""
        if not self.path.exists():
            return []
        with self.path.open(newline="", encoding="utf-8") as fh:
            return list(csv.DictReader(fh))

    def truncate(self, keep: int) -> None:
        """Keep the first ``keep`` rows (rows logged after the checkpoint we resume from go)."""
        self._write_all(self.rows()[:keep])

    def _write_all(self, rows: list[dict[str, str]]) -> None:
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=self.columns, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in self.columns})
        atomic_write(self.path, buf.getvalue().encode("utf-8"))

    def append(self, row: dict[str, Any]) -> None:
        """Append one row (missing columns empty, extra keys ignored) as one complete line."""
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=self.columns, lineterminator="\n", extrasaction="ignore")
        w.writerow({k: _fmt(row.get(k, "")) for k in self.columns})
        line = buf.getvalue().encode("utf-8")
        try:
            fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
            try:
                written = os.write(fd, line)
                if written != len(line):  # a short write: undo it, so no half row stays
                    os.ftruncate(fd, os.fstat(fd).st_size - written)
                    raise OSError(28, "short write (disk full?)")
                os.fsync(fd)
            finally:
                os.close(fd)
        except OSError as exc:
            raise CheckpointError(f"cannot append to {self.path}: {exc.strerror or exc}") from None


def _fmt(v: Any) -> str:
    """Numbers in a compact, exact-enough text form (floats to 6 significant digits)."""
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return f"{v:.6g}"
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return str(int(f)) if f.is_integer() and abs(f) < 2**53 else f"{f:.6g}"
