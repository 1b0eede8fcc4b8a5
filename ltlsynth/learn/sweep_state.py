"""Where one run of a sweep stands, read from its run folder alone: new, to resume, trained but
not evaluated, or done; and its training time line from metrics.csv.

A sweep marks a run folder with ``sweep-run.json`` (written atomically): ``{"job": …,
"train": …}`` once training finished, and ``"eval"`` added once the deployed policy was
evaluated. Without the marker, ``checkpoints/last.pt`` means a training that was stopped (a
killed worker, Ctrl-C) and is resumed from it. The decision is made where the run trains, so it
holds on a cluster too.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ltlsynth.automata.io.files import write_atomic
from ltlsynth.learn.sweep_table import finite

__all__ = [
    "MARKER",
    "Decision",
    "decide",
    "first_reach",
    "identity_changes",
    "latest",
    "read_marker",
    "trained_seconds",
    "write_marker",
]

MARKER = "sweep-run.json"
"""The file in a run folder that says how far its sweep run got."""
LAST = Path("checkpoints") / "last.pt"
METRICS = "metrics.csv"


@dataclass(frozen=True)
class Decision:
    """What a run needs next: "new" (train from scratch), "resume" (from last.pt), "evaluate"
    (trained; ``marker`` holds the training's summary) or "done" (``marker`` holds it all)."""

    kind: str
    marker: dict[str, Any] | None = None


def read_marker(run_dir: Path) -> dict[str, Any] | None:
    """The run folder's sweep marker, or None where there is none or it cannot be read (a
    marker cut short is taken as absent: the run is trained or evaluated again)."""
    try:
        data = json.loads((Path(run_dir) / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and isinstance(data.get("job"), dict) else None


def write_marker(run_dir: Path, data: dict[str, Any]) -> None:
    """Write the sweep marker atomically."""
    text = json.dumps(finite(data), indent=2, sort_keys=True, allow_nan=False) + "\n"
    write_atomic(Path(run_dir) / MARKER, text.encode("utf-8"))


def decide(run_dir: Path) -> Decision:
    """The next step of the run in ``run_dir`` (see ``Decision``)."""
    marker = read_marker(run_dir)
    if marker is not None and isinstance(marker.get("train"), dict):
        return Decision("done" if isinstance(marker.get("eval"), dict) else "evaluate", marker)
    if (Path(run_dir) / LAST).is_file():
        return Decision("resume")
    return Decision("new")


def _changes(stored: dict[str, Any], given: dict[str, Any], prefix: str) -> list[str]:
    diffs = []
    for key in sorted(set(stored) | set(given)):
        a, b = stored.get(key), given.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            diffs += _changes(a, b, f"{prefix}{key}.")
        elif a != b:
            diffs.append(f"{prefix}{key} (run: {a!r}, given: {b!r})")
    return diffs


def identity_changes(stored: dict[str, Any], given: dict[str, Any]) -> str:
    """'key (run: a, given: b)' for the first keys of a marker's job that differ from the job
    now asked for ('config.gamma' inside the config); '' when it is the same job."""
    return ", ".join(_changes(stored, given, "")[:3])


def _timeline(metrics: Path) -> Iterator[tuple[float, dict[str, str]]]:
    """(training seconds so far, row) per metrics.csv row. ``wall_s`` restarts at each resume,
    so where it falls the seconds of the segment before are added up; a segment shorter than
    its first row's interval is not told apart (it adds at most one logging interval)."""
    total = previous = 0.0
    try:
        with Path(metrics).open(encoding="utf-8", newline="") as fh:
            for row in csv.DictReader(fh):
                try:
                    wall = float(row.get("wall_s") or "nan")
                except ValueError:
                    continue
                if not math.isfinite(wall):
                    continue
                total += wall - previous if wall >= previous else wall
                previous = wall
                yield total, row
    except OSError:
        return


def latest(run_dir: Path) -> tuple[float, dict[str, str]] | None:
    """(seconds trained over every resume, the last metrics.csv row), None before the first."""
    last = None
    for point in _timeline(Path(run_dir) / METRICS):
        last = point
    return last


def trained_seconds(run_dir: Path) -> float:
    """Seconds trained so far in ``run_dir``, over every resume (0 for no metrics)."""
    last = latest(run_dir)
    return 0.0 if last is None else last[0]


def first_reach(run_dir: Path, rate: float | None) -> dict[str, Any]:
    """When a greedy check first reached ``rate`` (metrics.csv's ``best_check``): training
    seconds over every resume, gradient steps and rover-steps; ``{"reached": False}`` else."""
    if rate is not None:
        for seconds, row in _timeline(Path(run_dir) / METRICS):
            try:
                best = float(row.get("best_check") or "nan")
                if best >= rate:
                    return {
                        "reached": True,
                        "rate": rate,
                        "wall_s": seconds,
                        "grad_steps": int(float(row["grad_steps"])),
                        "env_steps": int(float(row["env_steps"])),
                    }
            except (KeyError, ValueError):
                continue
    return {"reached": False, "rate": rate}
