"""Where a sweep run stands, from its folder alone (new, resume, evaluate, done), and its training
time line across resumes from metrics.csv."""

from __future__ import annotations

from pathlib import Path

import pytest

from ltlsynth.learn.sweep_state import (
    MARKER,
    decide,
    first_reach,
    identity_changes,
    latest,
    read_marker,
    trained_seconds,
    write_marker,
)

HEADER = "iteration,env_steps,grad_steps,best_check,wall_s\n"


def metrics(run: Path, rows: list[tuple[int, float, float]]) -> None:
    """metrics.csv with rows of (grad steps, best check, wall_s)."""
    run.mkdir(parents=True, exist_ok=True)
    text = HEADER + "".join(
        f"{i},{10 * g},{g},{b},{w}\n" for i, (g, b, w) in enumerate(rows, start=1)
    )
    (run / "metrics.csv").write_text(text)


def test_a_run_folder_goes_new_resume_evaluate_done(tmp_path: Path) -> None:
    run = tmp_path / "r-s0"
    assert decide(run).kind == "new"
    run.mkdir()
    (run / "run.json").write_text("{}")
    assert decide(run).kind == "new"  # killed before its first checkpoint: train again
    (run / "checkpoints").mkdir()
    (run / "checkpoints" / "last.pt").write_bytes(b"x")
    assert decide(run).kind == "resume"
    write_marker(run, {"job": {"seed": 0}, "train": {"grad_steps": 5}})
    d = decide(run)
    assert d.kind == "evaluate" and d.marker is not None and d.marker["train"]["grad_steps"] == 5
    write_marker(run, {**d.marker, "eval": {"success_rate": 0.5}})
    d = decide(run)
    assert d.kind == "done" and d.marker is not None and d.marker["eval"]["success_rate"] == 0.5


@pytest.mark.parametrize("text", ["", "{", "[]", '{"train": {}}', '{"job": 3, "train": {}}'])
def test_an_unreadable_marker_counts_as_none(tmp_path: Path, text: str) -> None:
    (tmp_path / MARKER).write_text(text)
    assert read_marker(tmp_path) is None
    assert decide(tmp_path).kind == "new"


def test_the_marker_is_strict_json_without_nan(tmp_path: Path) -> None:
    write_marker(tmp_path, {"job": {}, "train": {"best_score": float("nan")}})
    assert "NaN" not in (tmp_path / MARKER).read_text()
    assert read_marker(tmp_path) == {"job": {}, "train": {"best_score": None}}


def test_training_time_adds_up_the_segments_of_each_resume(tmp_path: Path) -> None:
    # 0-30 s, then resumed (wall_s restarts) for 20 s more
    metrics(tmp_path, [(1, 0.1, 10), (2, 0.5, 20), (3, 0.6, 30), (4, 0.7, 5), (5, 0.96, 20)])
    assert trained_seconds(tmp_path) == pytest.approx(50)
    seconds, row = latest(tmp_path) or (0.0, {})
    assert seconds == pytest.approx(50) and row["grad_steps"] == "5"
    reach = first_reach(tmp_path, 0.95)
    assert reach == {"reached": True, "rate": 0.95, "wall_s": 50, "grad_steps": 5, "env_steps": 50}
    assert first_reach(tmp_path, 0.6)["wall_s"] == pytest.approx(30)


def test_no_metrics_or_no_target_is_not_reached(tmp_path: Path) -> None:
    assert trained_seconds(tmp_path) == 0.0 and latest(tmp_path) is None
    assert first_reach(tmp_path, 0.9) == {"reached": False, "rate": 0.9}
    metrics(tmp_path, [(1, float("nan"), 3), (2, 0.2, float("nan")), (3, 0.5, 9)])
    assert first_reach(tmp_path, 0.9) == {"reached": False, "rate": 0.9}
    assert first_reach(tmp_path, None) == {"reached": False, "rate": None}
    assert trained_seconds(tmp_path) == pytest.approx(9)


def test_identity_changes_name_the_differing_keys_inside_the_config() -> None:
    stored = {"spec": "a", "config": {"gamma": 0.9, "seed": 1}}
    assert identity_changes(stored, stored) == ""
    given = {"spec": "a", "config": {"gamma": 0.99, "seed": 1}}
    assert identity_changes(stored, given) == "config.gamma (run: 0.9, given: 0.99)"
    assert identity_changes(stored, {**given, "spec": "b"}).startswith("config.gamma")
