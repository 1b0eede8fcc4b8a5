"""Run folders, data-only atomic checkpoints and the append-only metrics file.

Layout of a run folder::

    RUN_DIR/
      spec.ltl           the mission as given (spec.hoa when it is an HOA automaton)
      ldba.hoa, ldba.svg the automaton
      config.toml        the resolved DDPGConfig
      run.json           map path, env settings, algo, seed, module names, format, digests
      metrics.csv        one row per logging interval (appended; never a half row)
      tensorboard/       the same rows as TensorBoard scalars (only if tensorboard is installed)
      checkpoints/last.pt   full training state (resume bit-for-bit)
      checkpoints/best.pt   deployed policy with the best rolling success rate
      eval.json          written by ``ltlsynth evaluate``
      bound.npz, .json   the ceiling's value table and numbers (``ltlsynth bound``,
                         ``evaluate --ceiling``; see ltlsynth.learn.ceiling), bound.png
      policy.npz         instead of checkpoints, in a folder of ``ltlsynth bound``: the DP's
                         table policy (run.json ``"policy": "table"``)

A checkpoint is data: tensors and plain containers (dict, list, tuple, str, int, float, bool,
None) that ``torch.load(weights_only=True)`` reads without running code. numpy arrays and
scalars travel as tagged tensors (``{"__numpy__": tensor, "scalar": bool}``), the LDBA as its
HOA text; the environment is rebuilt from the spec and the map. Every file that is replaced is
written by ``ltlsynth.automata.io.files.write_atomic``, so a crash or a full disk never leaves a
half checkpoint.
"""

from __future__ import annotations

import csv
import io
import json
import os
import pickle
import pickletools
import warnings
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ltlsynth.automata.io.files import TEMP_GLOB, write_atomic
from ltlsynth.automata.io.hoa import looks_like_hoa
from ltlsynth.errors import CheckpointError

__all__ = [
    "FORMAT",
    "OLDER",
    "MetricsLog",
    "RunDir",
    "decode",
    "encode",
    "load_checkpoint",
    "save_checkpoint",
]

FORMAT = "ltlsynth-ddpg-2"
"""Tag stored in every checkpoint (and run.json); a file without it is not one of ours."""
OLDER = ("ltlsynth-ddpg-1",)
"""Tags of earlier, pickled formats, which are refused rather than unpickled."""
_NUMPY = "__numpy__"


def encode(value: Any) -> Any:
    """``value`` with numpy arrays and scalars as tagged tensors; TypeError on anything that is
    not a tensor or plain data (so no object is ever pickled into a checkpoint)."""
    if isinstance(value, torch.Tensor):
        return value.detach()
    if isinstance(value, np.ndarray | np.generic):
        arr = np.asarray(value)  # shared, not copied: torch.save writes it at once
        if not (arr.flags.c_contiguous and arr.flags.writeable):
            arr = arr.copy()
        return {_NUMPY: torch.from_numpy(arr), "scalar": isinstance(value, np.generic)}
    if isinstance(value, dict):
        if not all(isinstance(k, str | int) for k in value):
            raise TypeError("checkpoint dict keys must be str or int")
        return {k: encode(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        items = [encode(v) for v in value]
        return items if isinstance(value, list) else tuple(items)
    if value is None or isinstance(value, bool | int | float | str | bytes):
        return value
    raise TypeError(f"a checkpoint holds data only, not {type(value).__name__}")


def decode(value: Any) -> Any:
    """The inverse of ``encode``: tagged tensors back to numpy arrays and scalars."""
    if isinstance(value, dict):
        if _NUMPY in value:
            arr = value[_NUMPY].numpy()
            return arr[()] if value.get("scalar") else arr
        return {k: decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [decode(v) for v in value]
    if isinstance(value, tuple):
        return tuple(decode(v) for v in value)
    return value


def save_checkpoint(path: Path, payload: dict[str, Any]) -> None:
    """Serialise ``payload`` (tensors, numpy, plain data) atomically, tagged with FORMAT."""
    buf = io.BytesIO()
    torch.save(encode({"format": FORMAT, **payload}), buf)
    write_atomic(path, buf.getvalue())


def load_checkpoint(path: Path, device: torch.device | str = "cpu") -> dict[str, Any]:
    """Read a checkpoint as data (``weights_only=True``: nothing in the file runs);
    CheckpointError when it is missing, unreadable, of an older format or not ours."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint at {path}")
    try:
        with warnings.catch_warnings():  # torch warns about foreign pickle protocols
            warnings.simplefilter("ignore")
            data = torch.load(path, map_location=device, weights_only=True)
    except Exception as exc:
        tags, objects = _scan(path)
        if set(tags) & set(OLDER):
            raise CheckpointError(
                f"{path}: made by an older ltlsynth (a pickled checkpoint, which is not "
                "loaded: it could run code); retrain"
            ) from None
        if objects and isinstance(exc, pickle.UnpicklingError):
            raise CheckpointError(
                f"{path}: not a data-only checkpoint: it asks to load {objects[0]}, which "
                "could run code; refused"
            ) from None
        raise CheckpointError(f"{path}: corrupt checkpoint ({type(exc).__name__})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        if isinstance(data, dict) and data.get("format") in OLDER:
            raise CheckpointError(f"{path}: made by an older ltlsynth; retrain")
        raise CheckpointError(f"{path}: not an ltlsynth checkpoint (format tag missing)")
    return decode(data)


def _scan(path: Path) -> tuple[list[str], list[str]]:
    """The strings and the Python objects (module.name) a checkpoint's pickle names, read by
    ``pickletools``, which parses the opcodes and executes nothing; objects outside torch's own
    tensor rebuilding come first (the one to name in a refusal)."""
    try:
        with zipfile.ZipFile(path) as zf:
            name = next(n for n in zf.namelist() if n.endswith("data.pkl"))
            stream = zf.read(name)
    except (OSError, zipfile.BadZipFile, StopIteration):
        stream = path.read_bytes()
    strings: list[str] = []
    objects: list[str] = []
    try:
        for op, arg, _ in pickletools.genops(stream):
            if isinstance(arg, str):
                if op.name == "GLOBAL":
                    objects.append(arg.replace(" ", "."))
                else:
                    strings.append(arg)
            elif op.name == "STACK_GLOBAL" and len(strings) >= 2:
                objects.append(".".join(strings[-2:]))
    except Exception:  # not a pickle at all: nothing it names is known
        return strings, objects
    ordinary = ("torch.", "collections.OrderedDict")
    return strings, sorted(objects, key=lambda o: o.startswith(ordinary))


class RunDir:
    """Paths inside a run folder (see the module docstring)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    spec = property(lambda self: self.root / "spec.ltl")
    spec_hoa = property(lambda self: self.root / "spec.hoa")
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

    def spec_for(self, spec_text: str) -> Path:
        """Where the mission ``spec_text`` is kept: spec.hoa for an HOA automaton, else spec.ltl."""
        return self.spec_hoa if looks_like_hoa(spec_text) else self.spec

    def write_text(self, path: Path, text: str) -> None:
        """Atomically write a text file of the run."""
        write_atomic(path, text.encode("utf-8"))

    def write_json(self, path: Path, data: Any) -> None:
        """Atomically write a JSON file of the run."""
        self.write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")

    def remove_stale_temps(self) -> list[Path]:
        """Delete the temporary files an interrupted write (SIGKILL, power loss) left behind in
        checkpoints/ and of the run's own files; returns them."""
        own = [self.spec, self.spec_hoa, self.hoa, self.svg, self.config, self.info, self.metrics]
        stale = list((self.root / "checkpoints").glob(TEMP_GLOB))
        stale += [p for f in own for p in self.root.glob(f".{f.name}.*.tmp")]
        for p in stale:
            p.unlink(missing_ok=True)
        return stale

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
        write_atomic(self.path, buf.getvalue().encode("utf-8"))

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
