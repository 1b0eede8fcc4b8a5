"""The results of a sweep: one record per run, statistics per group (the same settings over
seeds: median, worst and best), the best run of each group marked, as markdown and as JSON.

A record is plain data (what ``ltlsynth.cli.sweep_task`` returns): ``name``, ``group``,
``seed``, ``status`` ("ok", "skipped" = finished before, "failed", "interrupted", "not
started"), the deployed policy's ``success_rate`` / ``fail_rate`` / ``timeout_rate``, and
``target``, when a greedy check first reached the target rate. A run that never reached it
counts as infinitely slow in the medians (shown "—", null in JSON).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from typing import Any

__all__ = [
    "EVALUATED",
    "best_runs",
    "document",
    "finite",
    "fmt",
    "group_stats",
    "markdown",
    "rank",
]

EVALUATED = ("ok", "skipped")
"""Statuses of runs whose deployed policy was evaluated (now or by an earlier sweep)."""


def _evaluated(records: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    return [r for r in records if r.get("status") in EVALUATED]


def _to_target(record: dict[str, Any], key: str) -> float:
    target = record.get("target") or {}
    return float(target[key]) if target.get("reached") else math.inf


def rank(record: dict[str, Any]) -> tuple[float, float, float, int]:
    """Sort key, best first: higher success, then sooner and fewer gradient steps to the
    target, then the lower seed."""
    return (
        -float(record["success_rate"]),
        _to_target(record, "wall_s"),
        _to_target(record, "grad_steps"),
        int(record.get("seed", 0)),
    )


def _median(values: list[float]) -> float:
    return statistics.median(values) if values else math.nan


def _groups(records: Sequence[dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        groups.setdefault(r["group"], []).append(r)
    return groups


def best_runs(records: Sequence[dict[str, Any]]) -> set[str]:
    """Names of the best evaluated run of each group."""
    return {
        min(done, key=rank)["name"]
        for runs in _groups(records).values()
        if (done := _evaluated(runs))
    }


def group_stats(records: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per group, in the order groups first appear: run counts, success median / worst / best,
    time and gradient steps to the target median / worst / best, median fail and time-out
    shares, and the best run's name."""
    out = []
    for group, runs in _groups(records).items():
        done = _evaluated(runs)
        success = [float(r["success_rate"]) for r in done]
        stats: dict[str, Any] = {
            "group": group,
            "cell": runs[0].get("cell"),
            "settings": runs[0].get("settings", {}),
            "runs": len(runs),
            "evaluated": len(done),
            "failed": sum(r.get("status") == "failed" for r in runs),
            "reached": sum(bool((r.get("target") or {}).get("reached")) for r in done),
            "success_median": _median(success),
            "success_worst": min(success, default=math.nan),
            "success_best": max(success, default=math.nan),
            "fail_median": _median([float(r["fail_rate"]) for r in done]),
            "timeout_median": _median([float(r["timeout_rate"]) for r in done]),
            "best_run": min(done, key=rank)["name"] if done else None,
        }
        for key, name in (("wall_s", "time_to_target"), ("grad_steps", "grad_steps_to_target")):
            values = [_to_target(r, key) for r in done]
            stats[f"{name}_median"] = _median(values)
            stats[f"{name}_worst"] = max(values, default=math.nan)
            stats[f"{name}_best"] = min(values, default=math.nan)
        stats["rover_steps_to_target_median"] = _median([_to_target(r, "env_steps") for r in done])
        out.append(stats)
    return out


def fmt(value: Any, kind: str) -> str:
    """A table cell ('%' a share, 's' seconds, else a count): '—' for a missing, NaN or
    infinite (never reached) value."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    if kind == "%":
        return f"{value:.1%}"
    if kind == "s":
        return f"{value:.0f} s"
    return f"{value:,.0f}"


def _table(head: list[str], rows: list[list[str]]) -> list[str]:
    return [
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
        *("| " + " | ".join(c.replace("|", "/") for c in row) + " |" for row in rows),
    ]


def _status(record: dict[str, Any]) -> str:
    text = str(record.get("status", ""))
    if text == "skipped":
        text = "finished before"
    if record.get("resumed") and text == "ok":
        text = "ok (resumed)"
    if record.get("error"):
        text += f": {record['error']}"
    return text


def markdown(records: Sequence[dict[str, Any]], target: float | None) -> str:
    """Two markdown tables: every run (the best of each group marked ★), then every group."""
    rate = "target" if target is None else f"{target:.0%}"
    best = best_runs(records)
    run_rows = []
    for r in records:
        done = r.get("status") in EVALUATED
        t = r.get("target") or {}
        run_rows.append(
            [
                r["name"],
                str(r.get("seed", "")),
                _status(r),
                fmt(r.get("success_rate") if done else None, "%"),
                fmt(r.get("fail_rate") if done else None, "%"),
                fmt(r.get("timeout_rate") if done else None, "%"),
                fmt(t.get("wall_s") if t.get("reached") else None, "s"),
                fmt(t.get("grad_steps") if t.get("reached") else None, "n"),
                fmt(r.get("grad_steps_per_s"), "n"),
                "★" if r["name"] in best else "",
            ]
        )
    lines = _table(
        [
            "run",
            "seed",
            "status",
            "success",
            "fail",
            "time-out",
            f"time to {rate}",
            f"grad steps to {rate}",
            "grad steps/s",
            "best",
        ],
        run_rows,
    )
    group_rows = []
    for g in group_stats(records):
        group_rows.append(
            [
                g["group"],
                f"{g['evaluated']}/{g['runs']}",
                fmt(g["success_median"], "%"),
                fmt(g["success_worst"], "%"),
                fmt(g["success_best"], "%"),
                f"{g['reached']}/{g['evaluated']}",
                fmt(g["time_to_target_median"], "s"),
                fmt(g["time_to_target_worst"], "s"),
                fmt(g["time_to_target_best"], "s"),
                fmt(g["grad_steps_to_target_median"], "n"),
                fmt(g["fail_median"], "%"),
                fmt(g["timeout_median"], "%"),
                g["best_run"] or "—",
            ]
        )
    group_head = [
        "group",
        "evaluated",
        "success (median)",
        "success (worst)",
        "success (best)",
        f"reached {rate}",
        "time to target (median)",
        "(worst)",
        "(best)",
        "grad steps to target (median)",
        "fail (median)",
        "time-out (median)",
        "best run",
    ]
    return "\n".join([*lines, "", *_table(group_head, group_rows)])


def finite(obj: Any) -> Any:
    """``obj`` with NaN and infinite floats as None, so that the JSON is strict."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [finite(v) for v in obj]
    return obj


def document(records: Sequence[dict[str, Any]], settings: dict[str, Any]) -> dict[str, Any]:
    """The JSON of a sweep: its settings, every run, every group and the best run overall."""
    done = _evaluated(records)
    return finite(
        {
            "settings": settings,
            "runs": list(records),
            "groups": group_stats(records),
            "best_run": min(done, key=rank)["name"] if done else None,
        }
    )
