"""``--until``: training stops at the first greedy check that reaches the rate and records the
time and steps it took; progress lines for logs and pipes."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
import torch
from learn_fixtures import SPEC, TINY, train_reach_avoid, write_map_files

from ltlsynth.cli.main import main
from ltlsynth.learn import run as run_module
from ltlsynth.learn.checkpoint import RunDir

torch.set_num_threads(1)

CHECKED = TINY.replace(eval_every=5, eval_starts=16, eval_modules=False)


def goal_everywhere(tmp_path):
    """A map that is all goal but one unsafe corner pixel: every policy succeeds (three cycles,
    then the dwell)."""
    labels = np.ones((20, 20), np.int16)
    labels[0, 19] = 2
    return write_map_files(tmp_path, labels, ("g", "u"))


def goal_nowhere(tmp_path):
    """A map whose goal is walled in by unsafe ground thicker than a step: no policy succeeds."""
    labels = np.zeros((20, 20), np.int16)
    labels[14:, 14:] = 2
    labels[18:, 18:] = 1
    return write_map_files(tmp_path, labels, ("g", "u"))


def test_until_stops_at_the_first_check_that_reaches_the_rate(tmp_path):
    out = tmp_path / "run"
    summary = train_reach_avoid(goal_everywhere(tmp_path), out, 10_000, CHECKED, until=0.5)
    target = summary["until"]
    assert target["reached"] and target["check"] == 1.0 and target["rate"] == 0.5
    assert summary["env_steps"] == 5 * CHECKED.num_envs  # the first check, at iteration 5
    assert target["env_steps"] == summary["env_steps"] and target["grad_steps"] >= 0
    info = json.loads(RunDir(out).info.read_text())
    assert info["until"]["reached"] is True
    with RunDir(out).metrics.open() as fh:
        rows = list(csv.DictReader(fh))
    assert float(rows[-1]["best_check"]) == 1.0  # the row at the target is written


def test_until_not_reached_says_so_and_keeps_the_budget_as_a_cap(tmp_path):
    out = tmp_path / "run"
    summary = train_reach_avoid(goal_nowhere(tmp_path), out, 240, config=CHECKED)
    assert summary["until"] is None  # no --until: the budget alone
    summary = train_reach_avoid(tmp_path / "map.toml", tmp_path / "run2", 240, CHECKED, until=0.9)
    assert summary["env_steps"] == 240 and summary["until"] == {
        "rate": 0.9,
        "check": 0.0,
        "reached": False,
    }


def test_progress_lines_go_to_stderr_without_a_terminal(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(run_module, "PROGRESS_EVERY", 0.0)
    train_reach_avoid(goal_nowhere(tmp_path), tmp_path / "run", 160, CHECKED, progress="lines")
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("synthesize")]
    assert len(lines) >= 10 and "gradient steps" in lines[-1] and "greedy check" in lines[-1]


@pytest.mark.parametrize("rate", ["1.5", "0", "-0.2", "abc", "150%", "nan"])
def test_until_rejects_a_rate_outside_0_to_1(tmp_path, capsys, rate):
    spec = tmp_path / "reach.ltl"
    spec.write_text(SPEC)
    legend = goal_nowhere(tmp_path)
    assert main(["synthesize", str(spec), "--map", str(legend), "--until", rate]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--until" in err[0]


def test_the_cli_reports_the_target(tmp_path, capsys):
    spec = tmp_path / "reach.ltl"
    spec.write_text(SPEC)
    legend = goal_everywhere(tmp_path)
    cfg = tmp_path / "c.toml"
    cfg.write_text("num_envs = 8\nhidden = [16]\nlearning_starts = 64\neval_every = 5\n")
    out = tmp_path / "run"
    args = ["synthesize", str(spec), "--map", str(legend), "--out", str(out), "--config", str(cfg)]
    assert main([*args, "--until", "95%", "--steps", "4000", "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "target reached: a greedy check scored 100.0% (≥ 95.0%)" in text
