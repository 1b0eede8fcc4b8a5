"""TensorBoard event files of a training run: the metrics.csv rows as scalars (step = env_steps),
closed on errors, purged past the checkpoint on --resume; without tensorboard, nothing at all.

Event files are read back with tensorboard's own EventAccumulator, which applies the purge
(SessionLog START) convention exactly as the TensorBoard UI does.
"""

from __future__ import annotations

import sys
import time

import pytest
import torch
from learn_fixtures import (
    reach_avoid_labels,
    train_reach_avoid,
    write_map_files,
)

from ltlsynth.learn.checkpoint import MetricsLog, RunDir
from ltlsynth.learn.modular_ddpg import ModularDDPG

torch.set_num_threads(1)

COLUMNS = ("success_rate", "mean_return", "critic_loss_q0", "grad_steps")


@pytest.fixture
def legend(tmp_path):
    return write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"))


def scalars(out, tag):
    """(step, value) pairs of one tag, as TensorBoard shows them (purges applied)."""
    ea_mod = pytest.importorskip("tensorboard.backend.event_processing.event_accumulator")
    acc = ea_mod.EventAccumulator(str(RunDir(out).root / "tensorboard"))
    acc.Reload()
    return [(e.step, e.value) for e in acc.Scalars(tag)]


def assert_events_match_csv(out):
    rows = MetricsLog(RunDir(out).metrics, []).rows()
    steps = [int(r["env_steps"]) for r in rows]
    for tag in COLUMNS:
        events = scalars(out, tag)
        assert [s for s, _ in events] == steps, tag
        expected = [float(r[tag]) for r in rows]
        assert [v for _, v in events] == pytest.approx(expected, rel=1e-5, abs=1e-9), tag
    return rows


def test_event_files_hold_one_scalar_per_metrics_column_per_row(legend, tmp_path):
    pytest.importorskip("tensorboard")
    out = tmp_path / "run"
    train_reach_avoid(legend, out, 320)
    rows = assert_events_match_csv(out)
    assert len(rows) == 320 // 8 // 5
    assert {s for s, _ in scalars(out, "swa_modules")} == {int(r["env_steps"]) for r in rows}


def test_an_error_still_closes_the_events_and_resume_purges_the_tail(legend, tmp_path, monkeypatch):
    pytest.importorskip("tensorboard")
    out = tmp_path / "run"
    original = ModularDDPG.iterate

    def fail_at_47(self):
        original(self)
        if self.iterations == 47:  # last checkpoint at 40, one more row logged at 45
            raise RuntimeError("simulated crash")

    monkeypatch.setattr(ModularDDPG, "iterate", fail_at_47)
    with pytest.raises(RuntimeError, match="simulated crash"):
        train_reach_avoid(legend, out, 640)
    monkeypatch.setattr(ModularDDPG, "iterate", original)
    assert [s for s, _ in scalars(out, "success_rate")][-1] == 45 * 8  # flushed despite the error
    # Event file names carry a whole-second timestamp and are read in name order: make the
    # resumed session's file sort after the crashed one's, as it always does outside a test.
    time.sleep(1.1)
    train_reach_avoid(legend, out, 640, resume=True)
    rows = assert_events_match_csv(out)
    assert len(rows) == 640 // 8 // 5  # the row at 45 is logged once, by the resumed session


def test_without_tensorboard_the_run_works_and_writes_no_events(
    legend, tmp_path, monkeypatch, capsys
):
    monkeypatch.setitem(sys.modules, "tensorboard", None)  # import now raises ImportError
    monkeypatch.setitem(sys.modules, "torch.utils.tensorboard", None)
    out = tmp_path / "run"
    summary = train_reach_avoid(legend, out, 160)
    assert summary["env_steps"] == 160
    assert len(MetricsLog(RunDir(out).metrics, []).rows()) == 160 // 8 // 5
    assert not (out / "tensorboard").exists()
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
