"""``ltlsynth sweep`` without Ray: every bad argument is one line and exit 1 before anything is
written or Ray starts (fuzzed), a missing Ray says how to install it, and one run of a sweep
(the function each Ray task runs) trains, evaluates, is skipped once finished, resumes from its
checkpoint after a stop, and refuses a folder of other settings."""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from pathlib import Path

import pytest
from cli_fuzz_helpers import FUZZ, assert_refused, run
from hypothesis import given
from hypothesis import strategies as st
from sweep_fixtures import SWEEP_TINY, tiny_mission

from ltlsynth.cli.sweep_task import run_job, run_sequentially
from ltlsynth.learn.config import config_to_toml
from ltlsynth.learn.sweep_plan import Cell, RunOptions, plan
from ltlsynth.learn.sweep_state import MARKER


@pytest.fixture(scope="module")
def mission(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Path]:
    return tiny_mission(tmp_path_factory.mktemp("mission"))


def sweep(capsys, mission, out: Path, *extra: str) -> tuple[int, str, str]:
    spec, legend, config = mission
    return run(capsys, "sweep", spec, "--map", legend, "--config", config, "--out", out, *extra)


@pytest.mark.parametrize(
    ("extra", "needles"),
    [
        (["--seeds", "3-1"], ["--seeds", "runs backwards"]),
        (["--seeds=-1"], ["--seeds", "bad part"]),
        (["--set", "gamma=7"], ["--set gamma=7", "gamma must be in (0, 1]"]),
        (["--set", "bogus=1"], ["--set 'bogus'", "unknown config key"]),
        (["--set", "seed=1"], ["--set seed", "--seeds"]),
        (["--set", "n_step=2", "--set", "n_step=3"], ["--set n_step: given twice"]),
        (["--set", "buffer_size=16"], ["--set buffer_size=16", "at least batch_size"]),
        (["--time", "soon"], ["--time 'soon'"]),
        (["--time", "0s"], ["--time '0s'", "more than 0 seconds"]),
        (["--steps", "0"], ["--steps must be in 1.."]),
        (["--until", "2"], ["--until '2'"]),
        (["--target", "0"], ["--target '0'"]),
        (["--set", "eval_every=0", "--until", "0.9"], ["--until", "eval_every = 0"]),
        (["--grid-size", "0"], ["--grid-size must be in 1.."]),
        (["--workers", "0"], ["--workers must be in 1.."]),
        (["--retries", "-1"], ["--retries must be in 0..100"]),
        (["--workers", "2", "--address", "auto"], ["--workers sizes the local Ray"]),
        (["--address", " "], ["--address: empty"]),
        (["--cells", "a"], ["--cells", "is a mission, not a suite"]),
        (["--preset", "nope"], ["unknown preset 'nope'"]),
        (["--max-states", "1"], ["1"]),
    ],
)
def test_a_bad_argument_is_one_line_and_nothing_is_written(
    capsys, mission, tmp_path: Path, extra: list[str], needles: list[str]
) -> None:
    out = tmp_path / "out"
    code, _, err = sweep(capsys, mission, out, *extra)
    assert_refused(code, err, *needles)
    assert not out.exists()


def test_a_suite_and_a_mission_take_their_own_options(capsys, mission, tmp_path: Path) -> None:
    spec, legend, _ = mission
    suite = tmp_path / "s.toml"
    suite.write_text(f'cells = [{{ name = "ra", spec = "{spec}", map = "{legend}" }}]\n')
    code, _, err = run(capsys, "sweep", suite, "--map", legend, "--out", tmp_path / "o")
    assert_refused(code, err, "--map: the suite", "names each cell's map")
    code, _, err = run(capsys, "sweep", suite, "--cells", "xy", "--out", tmp_path / "o")
    assert_refused(code, err, "--cells: no cell 'xy'", "cells: ra")
    code, _, err = run(capsys, "sweep", spec, "--out", tmp_path / "o")
    assert_refused(code, err, "--map: a mission", "needs its map")
    code, _, err = run(capsys, "sweep", spec, "--map", tmp_path / "none.toml", "--out", tmp_path)
    assert_refused(code, err, "none.toml")
    (tmp_path / "file").write_text("x")
    code, _, err = sweep(capsys, mission, tmp_path / "file")
    assert_refused(code, err, "--out", "not a directory")


@FUZZ
@given(seeds=st.text(max_size=24), setting=st.text(max_size=40))
def test_any_seeds_and_set_text_is_refused_in_one_line(
    capsys, mission, tmp_path: Path, seeds: str, setting: str
) -> None:
    spec, _, _ = mission
    missing = tmp_path / "missing.toml"  # so that an accepted combination stops at the map
    code, _, err = run(
        capsys, "sweep", spec, "--map", missing, f"--seeds={seeds}", f"--set={setting}",
        "--out", tmp_path / "out",
    )  # fmt: skip
    assert_refused(code, err)
    assert not (tmp_path / "out").exists()


def test_without_ray_the_sweep_says_how_to_install_it(
    capsys, mission, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray → ImportError
    out = tmp_path / "out"
    code, _, err = sweep(capsys, mission, out, "--seeds", "0-1")
    assert_refused(code, err, "not installed", "pip install 'ltlsynth[ray]'")
    assert not out.exists()


def options(**budget: float) -> RunOptions:
    fields = {"episodes": None, "steps": None, "seconds": None, **budget}
    return RunOptions(**fields, until=0.99, target=0.5, grid_size=200, max_states=100)


def test_a_run_trains_evaluates_is_skipped_then_resumes_after_a_stop(mission, tmp_path):
    spec, legend, config = mission
    (job,) = plan([Cell("ra", spec, legend, config)], [], (0,))
    out = tmp_path / "out"
    records: list[dict] = []
    run_sequentially([job], options(steps=240), out, records.append)
    (first,) = records
    assert first["status"] == "ok" and not first["resumed"], first
    assert 0 <= first["success_rate"] <= 1 and first["checkpoint"] == "best"
    folder = out / "ra-s0"
    assert (folder / "eval.json").is_file() and (folder / MARKER).is_file()
    assert "training" in (out / "ra-s0.log").read_text()

    again = run_job(job, options(steps=240), str(out))
    assert again["status"] == "skipped" and again["success_rate"] == first["success_rate"]

    (folder / MARKER).unlink()  # as if the worker died after its last checkpoint
    resumed = run_job(job, options(steps=480), str(out))
    assert resumed["status"] == "ok" and resumed["resumed"], resumed
    assert resumed["env_steps"] > first["env_steps"]
    assert "resuming after" in (out / "ra-s0.log").read_text()


def test_a_finished_folder_of_other_settings_is_refused_not_reused(mission, tmp_path):
    spec, legend, config = mission
    other = tmp_path / "other.toml"
    other.write_text(config_to_toml(SWEEP_TINY.replace(tau=0.02)))
    (job,) = plan([Cell("ra", spec, legend, config)], [], (0,))
    (changed,) = plan([Cell("ra", spec, legend, other)], [], (0,))
    out = tmp_path / "out"
    assert run_job(job, options(steps=120), str(out))["status"] == "ok"
    rec = run_job(changed, options(steps=120), str(out))
    assert rec["status"] == "failed"
    assert "holds a finished run of other settings (config.tau" in rec["error"]


def test_a_stop_mid_training_keeps_the_checkpoint_and_stops_the_sequence(mission, tmp_path):
    spec, legend, config = mission
    jobs = plan([Cell("ra", spec, legend, config)], [], (0, 1))
    out = tmp_path / "out"
    last = out / "ra-s0" / "checkpoints" / "last.pt"

    def interrupt_once_checkpointed() -> None:
        deadline = time.monotonic() + 240
        while not last.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        os.kill(os.getpid(), signal.SIGINT)

    records: list[dict] = []
    before = signal.signal(signal.SIGINT, signal.default_int_handler)  # as a fresh process has
    try:
        threading.Thread(target=interrupt_once_checkpointed, daemon=True).start()
        with pytest.raises(KeyboardInterrupt):
            run_sequentially(jobs, options(seconds=600), out, records.append)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # put back
    finally:
        signal.signal(signal.SIGINT, before)
    assert [r["status"] for r in records] == ["interrupted"]
    assert last.is_file() and not (out / "ra-s1").exists()
