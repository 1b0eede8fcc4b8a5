"""The sweep's results: per group median, worst and best over seeds, the best run of each group,
runs that never reached the target counted as infinitely slow; the markdown (a golden file) and
the strict JSON.

Refresh the golden file with ``UPDATE_GOLDEN=1 .venv/bin/pytest tests/test_sweep_table.py``.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import pytest

from ltlsynth.learn.sweep_table import best_runs, document, group_stats, markdown, rank

GOLDEN = Path(__file__).parent / "golden" / "sweep" / "table.md"


def run(name: str, seed: int, success: float, reached_s: float | None, **extra: Any) -> dict:
    """A finished run's record (reached_s None: never reached the target)."""
    target: dict[str, Any] = {"reached": False, "rate": 0.95}
    if reached_s is not None:
        target = {"reached": True, "rate": 0.95, "wall_s": reached_s}
        target |= {"grad_steps": int(100 * reached_s), "env_steps": int(1000 * reached_s)}
    return {
        "name": f"{name}-s{seed}",
        "group": name,
        "cell": name.split("-")[0],
        "settings": {},
        "seed": seed,
        "status": "ok",
        "success_rate": success,
        "fail_rate": (1 - success) / 2,
        "timeout_rate": (1 - success) / 2,
        "target": target,
        "grad_steps_per_s": 123.4,
        **extra,
    }


RECORDS = [
    run("ra", 0, 0.98, 30.0),
    run("ra", 1, 0.99, 50.0, resumed=True),
    run("ra", 2, 0.90, None),
    run("ra-gamma=0.9", 0, 0.99, 20.0, status="skipped"),
    {
        "name": "ra-gamma=0.9-s1",
        "group": "ra-gamma=0.9",
        "seed": 1,
        "status": "failed",
        "error": "the weights of module q0 are no longer finite | kept",
    },
    {"name": "ra-gamma=0.9-s2", "group": "ra-gamma=0.9", "seed": 2, "status": "not started"},
]


def test_group_statistics_over_the_evaluated_seeds() -> None:
    ra, gamma = group_stats(RECORDS)
    assert (ra["runs"], ra["evaluated"], ra["reached"]) == (3, 3, 2)
    assert (ra["success_median"], ra["success_worst"], ra["success_best"]) == (0.98, 0.90, 0.99)
    assert ra["time_to_target_median"] == 50.0  # 30, 50, never → the median is 50
    assert ra["time_to_target_worst"] == math.inf and ra["time_to_target_best"] == 30.0
    assert ra["grad_steps_to_target_median"] == 5000
    assert ra["best_run"] == "ra-s1"
    assert (gamma["runs"], gamma["evaluated"], gamma["failed"]) == (3, 1, 1)
    assert gamma["best_run"] == "ra-gamma=0.9-s0"


def test_the_best_run_is_the_highest_success_then_the_fastest_then_the_lowest_seed() -> None:
    a, b, c = run("g", 2, 0.9, 10.0), run("g", 1, 0.9, 10.0), run("g", 0, 0.9, None)
    assert sorted([a, b, c], key=rank) == [b, a, c]
    assert best_runs([a, b, c, run("h", 0, 0.5, None)]) == {"g-s1", "h-s0"}
    assert best_runs([{"name": "x", "group": "x", "status": "failed"}]) == set()


def test_the_table_matches_its_golden_file() -> None:
    text = markdown(RECORDS, 0.95) + "\n"
    if os.environ.get("UPDATE_GOLDEN"):
        GOLDEN.parent.mkdir(parents=True, exist_ok=True)
        GOLDEN.write_text(text, encoding="utf-8")
    assert text == GOLDEN.read_text(encoding="utf-8")


@pytest.mark.parametrize("records", [[], RECORDS[4:]])
def test_a_sweep_without_evaluated_runs_still_has_a_table(records: list[dict]) -> None:
    text = markdown(records, None)
    assert text.count("\n| ") >= 1 and "time to target" in text
    assert document(records, {})["best_run"] is None


def test_the_json_is_strict_and_names_the_best_run_overall() -> None:
    doc = document(RECORDS, {"seeds": [0, 1, 2]})
    text = json.dumps(doc, allow_nan=False)
    assert json.loads(text)["best_run"] in ("ra-s1", "ra-gamma=0.9-s0")
    assert doc["best_run"] == "ra-gamma=0.9-s0"  # 99 % like ra-s1, and sooner
    assert doc["groups"][0]["time_to_target_worst"] is None  # infinite → null
