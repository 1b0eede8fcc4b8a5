"""What a sweep shows while it runs: a line per finished run, and the live table of --watch
(finished, training with its seconds and best check, or waiting), read from the run folders."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from ltlsynth.cli import sweep_progress
from ltlsynth.cli.sweep_progress import Progress, describe
from ltlsynth.learn.sweep_plan import Cell, plan

OK = {
    "name": "ra-s0",
    "status": "ok",
    "success_rate": 0.975,
    "fail_rate": 0.02,
    "timeout_rate": 0.005,
    "target": {"reached": True, "rate": 0.95, "wall_s": 41.2, "grad_steps": 5120},
    "grad_steps": 9000,
    "train_s": 70.4,
}


def test_a_finished_run_in_a_few_words() -> None:
    assert describe(OK) == (
        "success 97.5% (fail 2.0%, time-out 0.5%); 95% after 41 s, 5,120 grad steps; "
        "9,000 gradient steps in 70 s"
    )
    resumed = describe({**OK, "status": "skipped", "resumed": True, "target": {"rate": 0.95}})
    assert resumed.startswith("finished before: success 97.5%")
    assert "95% not reached" in resumed and resumed.endswith("(resumed from its checkpoint)")
    assert describe({"status": "failed", "error": "boom"}) == "failed: boom"
    assert describe({"status": "not started"}) == "not started"


def test_lines_and_the_live_table(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    jobs = plan([Cell("ra", tmp_path / "ra.ltl", tmp_path / "map.toml")], [], (0, 1, 2))
    (tmp_path / "ra-s1").mkdir()
    (tmp_path / "ra-s1" / "metrics.csv").write_text(
        "grad_steps,best_check,wall_s\n10,nan,2.0\n1234,0.5,12.6\n"
    )
    monkeypatch.setattr(sweep_progress, "WATCH_PIPE_S", 0.0)
    stream = io.StringIO()
    progress = Progress(jobs, tmp_path, bar=True, watch=True, stream=stream)
    progress.done(OK)
    progress.tick()
    progress.close()
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("[1/3 ") and lines[0].endswith("] ra-s0: " + describe(OK))
    assert lines[1].startswith("sweep: 1/3 runs finished after ")
    rows = [ln for ln in lines if ln.startswith("| ra-")]
    assert rows[0].startswith("| ra-s0 | success 97.5%")
    assert rows[1] == "| ra-s1 | training | 13 s | 1,234 | 50.0% |"
    assert rows[2] == "| ra-s2 | waiting |  |  |  |"
