"""Smoke tests: a few hundred steps of training into a run folder, then evaluate, render, plot;
Ctrl-C + --resume reproduces an uninterrupted run; bad run folders give clean errors."""

from __future__ import annotations

import json
import os
import signal

import cv2
import pytest
import torch
from learn_fixtures import (
    SPEC,
    TINY,
    reach_avoid_labels,
    train_reach_avoid,
    write_map_files,
)

from ltlsynth.cli.main import main
from ltlsynth.errors import CheckpointError, WriteError
from ltlsynth.learn.checkpoint import MetricsLog, RunDir, load_checkpoint
from ltlsynth.learn.modular_ddpg import ModularDDPG
from ltlsynth.learn.run import TIME_COLUMNS

torch.set_num_threads(1)


@pytest.fixture
def legend(tmp_path):
    return write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"))


def reproducible(rows):
    return [{k: v for k, v in r.items() if k not in TIME_COLUMNS} for r in rows]


def test_synthesize_then_evaluate_render_plot(legend, tmp_path, capsys):
    out = tmp_path / "run"
    summary = train_reach_avoid(legend, out, 480)
    assert summary["env_steps"] == 480 and summary["grad_steps"] > 0
    run = RunDir(out)
    for path in (run.spec, run.config, run.info, run.metrics, run.last, run.best):
        assert path.is_file(), path
    rows = MetricsLog(run.metrics, []).rows()
    assert len(rows) == 480 // 8 // 5
    assert "critic_loss_q0" in rows[0] and "critic_loss_q1" in rows[0]

    assert main(["evaluate", str(out), "--starts", "random:40", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["trials"] == 40
    total = result["success_rate"] + result["fail_rate"] + result["timeout_rate"]
    assert total == pytest.approx(1.0)
    assert json.loads(run.eval.read_text())["trials"] == 40
    assert main(["evaluate", str(out), "--starts", "3,10", "--runs", "5"]) == 0
    assert main(["evaluate", str(out), "--starts", "grid", "--checkpoint", "best"]) == 0

    png, mp4 = tmp_path / "paths.png", tmp_path / "paths.mp4"
    assert (
        main(
            [
                "render",
                str(out),
                "--start",
                "3,10",
                "--start",
                "2,18",
                "-o",
                str(png),
                "--video",
                str(mp4),
            ]
        )
        == 0
    )
    picture = cv2.imread(str(png))
    assert picture is not None and picture.shape[1] > 800 and picture.std() > 20
    assert mp4.stat().st_size > 1000
    curves = tmp_path / "curves.png"
    assert main(["plot", str(out), "-o", str(curves)]) == 0
    picture = cv2.imread(str(curves))
    assert picture is not None and picture.shape[1] > 800 and picture.std() > 20
    assert main(["plot", str(out), "-o", str(tmp_path / "curves.pdf")]) == 0
    assert (tmp_path / "curves.pdf").read_bytes().startswith(b"%PDF")


def interrupted_then_resumed(legend, out, monkeypatch, config=TINY) -> dict:
    """640 rover-steps into ``out``, with Ctrl-C at iteration 37 and ``--resume`` after it."""
    original = ModularDDPG.iterate

    def interrupt_at_37(self):
        original(self)
        if self.iterations == 37:
            os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(ModularDDPG, "iterate", interrupt_at_37)
    with pytest.raises(KeyboardInterrupt) as stopped:
        train_reach_avoid(legend, out, 640, config=config)
    stopped.value.restore()  # the previous Ctrl-C handler again
    monkeypatch.setattr(ModularDDPG, "iterate", original)
    return train_reach_avoid(legend, out, 640, config=config, resume=True)


def test_ctrl_c_then_resume_matches_an_uninterrupted_run(legend, tmp_path, monkeypatch):
    full, cut = tmp_path / "full", tmp_path / "cut"
    train_reach_avoid(legend, full, 640)
    summary = interrupted_then_resumed(legend, cut, monkeypatch)
    assert summary["env_steps"] == 640
    a = MetricsLog(RunDir(full).metrics, []).rows()
    b = MetricsLog(RunDir(cut).metrics, []).rows()
    assert len(a) == len(b) == 16
    assert reproducible(a) == reproducible(b)


def test_same_seed_same_metrics_and_metrics_rows_after_the_checkpoint_are_dropped(legend, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    train_reach_avoid(legend, a, 400)
    train_reach_avoid(legend, b, 400)
    rows_a = MetricsLog(RunDir(a).metrics, []).rows()
    assert reproducible(rows_a) == reproducible(MetricsLog(RunDir(b).metrics, []).rows())
    # a crash after the last checkpoint leaves extra rows; resuming drops them and re-logs
    with RunDir(b).metrics.open("a") as fh:
        fh.write(",".join(["999"] * len(rows_a[0])) + "\n")
    train_reach_avoid(legend, b, 480, resume=True)
    rows_b = MetricsLog(RunDir(b).metrics, []).rows()
    assert reproducible(rows_b[: len(rows_a)]) == reproducible(rows_a)
    assert all(r["iteration"] != "999" for r in rows_b)


def test_bad_run_folders_are_clean_errors(legend, tmp_path, capsys):
    assert main(["evaluate", str(tmp_path / "nowhere")]) == 1
    assert "not a run folder" in capsys.readouterr().err
    out = tmp_path / "run"
    train_reach_avoid(legend, out, 80)
    with pytest.raises(CheckpointError, match="already holds a training run"):
        train_reach_avoid(legend, out, 80)
    RunDir(out).last.write_bytes(b"not a checkpoint")
    assert main(["evaluate", str(out)]) == 1
    assert "corrupt checkpoint" in capsys.readouterr().err
    assert main(["evaluate", str(out), "--checkpoint", "best", "--starts", "99,99"]) == 1
    assert "outside the map" in capsys.readouterr().err
    with pytest.raises(CheckpointError, match="corrupt checkpoint"):
        train_reach_avoid(legend, out, 160, resume=True)


def test_synthesize_command_end_to_end(legend, tmp_path, capsys):
    spec = tmp_path / "reach.ltl"
    spec.write_text(SPEC)
    cfg = tmp_path / "tiny.toml"
    cfg.write_text("hidden = [32, 32]\nlearning_starts = 64\nbatch_size = 32\nlog_every = 5\n")
    out = tmp_path / "run"
    rc = main(
        [
            "synthesize",
            str(spec),
            "--map",
            str(legend),
            "--out",
            str(out),
            "--steps",
            "320",
            "--config",
            str(cfg),
            "--seed",
            "1",
            "--num-envs",
            "8",
            "--no-progress",
        ]
    )
    assert rc == 0, capsys.readouterr().err
    assert "run folder" in capsys.readouterr().out
    assert RunDir(out).last.is_file()
    bad = tmp_path / "bad.toml"
    bad.write_text("learnig_rate = 1\n")
    assert main(["synthesize", str(spec), "--map", str(legend), "--config", str(bad)]) == 1
    assert "unknown config key 'learnig_rate'" in capsys.readouterr().err


def test_a_full_disk_leaves_the_old_checkpoint_and_no_temp_file(tmp_path, monkeypatch):
    from ltlsynth.learn import checkpoint

    target = tmp_path / "last.pt"
    checkpoint.save_checkpoint(target, {"x": 1})
    real_fsync = os.fsync

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(checkpoint.os, "fsync", full)
    with pytest.raises(WriteError, match="No space left on device"):
        checkpoint.save_checkpoint(target, {"x": 2})
    monkeypatch.setattr(checkpoint.os, "fsync", real_fsync)
    assert checkpoint.load_checkpoint(target)["x"] == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["last.pt"]


def test_greedy_checks_are_logged_and_pick_the_best_checkpoint(legend, tmp_path):
    out = tmp_path / "run"
    cfg = TINY.replace(eval_every=10, eval_starts=16)
    train_reach_avoid(legend, out, 640, config=cfg)
    rows = MetricsLog(RunDir(out).metrics, []).rows()
    scores = [float(r["eval_success"]) for r in rows]
    assert all(s != s for s in scores[:1])  # NaN until the first check (iteration 10)
    checked = [s for s in scores if s == s]
    assert checked and all(0.0 <= s <= 1.0 for s in checked)
    best = load_checkpoint(RunDir(out).best)
    assert best["kind"] == "best" and best["score"] == max(max(checked), 0.0)


def test_module_wise_checks_and_focused_starts_survive_ctrl_c_and_resume(
    legend, tmp_path, monkeypatch
):
    cfg = TINY.replace(
        eval_every=10,
        eval_starts=16,
        eval_modules=True,
        exploring_starts=0.5,
        explore_failures=0.5,
        explore_failures_after=0.0,  # focus every state from the first check on
    )
    full, cut = tmp_path / "full", tmp_path / "cut"
    train_reach_avoid(legend, full, 640, config=cfg)
    summary = interrupted_then_resumed(legend, cut, monkeypatch, cfg)
    a, b = (load_checkpoint(RunDir(r).best) for r in (full, cut))
    assert a["source"] == b["source"] == summary["best_source"]
    assert a["score"] == b["score"]
    assert all(torch.equal(x, y) for x, y in zip(a["actor"], b["actor"], strict=True))
    records = [
        [
            r and (r["source"], r["estimate"])
            for r in load_checkpoint(RunDir(x).last)["check"]["records"]
        ]
        for x in (full, cut)
    ]
    assert records[0] == records[1] and len(records[0]) == 2
    rows = [reproducible(MetricsLog(RunDir(x).metrics, []).rows()) for x in (full, cut)]
    assert rows[0] == rows[1]  # the focused exploring starts travel in the checkpoint's env
    env = load_checkpoint(RunDir(full).last)["env"]
    assert env["focus_share"] == 0.5  # the run handed the checks' failures to the explorers
    assert any(len(points) for points in env["focus"].values())
