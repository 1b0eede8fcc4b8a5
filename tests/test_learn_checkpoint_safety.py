"""No run is silently corrupted and no checkpoint can run code: data-only checkpoints, the
checks of --resume, truthful messages, all-or-nothing files, signals and stale temp files."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
from learn_fixtures import (
    SPEC,
    TINY,
    open_reach_avoid_labels,
    reach_avoid_labels,
    reach_avoid_ldba,
    train_reach_avoid,
    write_map_files,
)

from ltlsynth.automata.io import files
from ltlsynth.cli.main import main
from ltlsynth.env.maps import load_map
from ltlsynth.errors import CheckpointError, Interrupted, TrainingError, WriteError
from ltlsynth.learn import render
from ltlsynth.learn.checkpoint import RunDir, load_checkpoint, save_checkpoint
from ltlsynth.learn.modular_ddpg import Budget, ModularDDPG
from ltlsynth.learn.run import synthesize

torch.set_num_threads(1)
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def legend(tmp_path):
    return write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"))


@pytest.fixture
def run(legend, tmp_path):
    out = tmp_path / "run"
    train_reach_avoid(legend, out, 160)
    return out


class Payload:
    """A pickle that would create a file when loaded (what a shared run folder could carry)."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


# ----- checkpoints are data -------------------------------------------------------------------
def test_checkpoints_load_with_weights_only_and_hold_the_ldba_as_hoa(run):
    for path in (RunDir(run).last, RunDir(run).best):
        raw = torch.load(path, weights_only=True)  # no pickled object in the file
        assert raw["ldba"] == RunDir(run).hoa.read_text()
    state = load_checkpoint(RunDir(run).last)
    assert isinstance(state["env"]["positions"], np.ndarray)
    assert state["learner"]["rng"]["bit_generator"] == "PCG64"
    info = json.loads(RunDir(run).info.read_text())
    assert set(info["digests"]) == {"spec", "map_legend", "map_image", "config", "env_config"}


def test_a_crafted_checkpoint_is_refused_and_runs_nothing(run, legend, tmp_path, capsys):
    marker = tmp_path / "pwned"
    torch.save(
        {"format": "ltlsynth-ddpg-2", "kind": "last", "x": Payload(marker)}, RunDir(run).last
    )
    with pytest.raises(CheckpointError, match=r"not a data-only checkpoint: it asks to load"):
        load_checkpoint(RunDir(run).last)
    assert main(["evaluate", str(run)]) == 1
    err = capsys.readouterr().err
    assert "refused" in err and err.count("\n") == 1 and "Traceback" not in err
    with pytest.raises(CheckpointError, match="refused"):
        train_reach_avoid(legend, run, 320, resume=True)
    assert not marker.exists()


def test_numpy_data_round_trips_with_its_types(tmp_path):
    rng = np.random.default_rng(5)
    rng.random(3)
    payload = {
        "rng": rng.bit_generator.state,  # 128-bit ints
        "f32": np.float32(2.5),
        "i64": np.arange(6, dtype=np.int64).reshape(2, 3)[:, ::2],  # not contiguous
        "mask": np.array([True, False]),
        "nested": [(1, 2.0, "x"), {"7": None}],
        "focus": {3: np.zeros(2, np.int64)},
    }
    save_checkpoint(tmp_path / "c.pt", payload)
    back = load_checkpoint(tmp_path / "c.pt")
    assert type(back["f32"]) is np.float32 and back["f32"] == 2.5
    assert back["i64"].tolist() == [[0, 2], [3, 5]] and back["mask"].dtype == bool
    assert back["nested"] == [(1, 2.0, "x"), {"7": None}] and 3 in back["focus"]
    again = np.random.default_rng()
    again.bit_generator.state = back["rng"]
    assert again.random() == rng.random()


def test_saving_refuses_objects_and_writes_nothing(tmp_path):
    with pytest.raises(TypeError, match="data only"):
        save_checkpoint(tmp_path / "c.pt", {"x": Payload(tmp_path / "m")})
    assert list(tmp_path.iterdir()) == []


def test_an_older_run_folder_is_refused_not_unpickled(run, legend, capsys):
    info = json.loads(RunDir(run).info.read_text())
    del info["format"]
    RunDir(run).info.write_text(json.dumps(info))
    assert main(["evaluate", str(run)]) == 1
    assert "made by an older ltlsynth" in capsys.readouterr().err
    with pytest.raises(CheckpointError, match=r"older ltlsynth.*retrain"):
        train_reach_avoid(legend, run, 320, resume=True)


def test_an_older_pickled_checkpoint_says_retrain(tmp_path):
    path = tmp_path / "last.pt"
    torch.save({"format": "ltlsynth-ddpg-1", "obs": np.zeros(3)}, path)  # numpy: a pickle
    with pytest.raises(CheckpointError, match=r"older ltlsynth.*retrain"):
        load_checkpoint(path)


# ----- --resume checks what it is given -------------------------------------------------------
def test_resume_refuses_another_spec_map_or_config(run, legend, tmp_path, capsys):
    def resume(spec=SPEC, map_legend=legend, config=TINY):
        return synthesize(
            spec_text=spec,
            ldba=reach_avoid_ldba(),
            lmap=load_map(map_legend),
            map_path=map_legend,
            out=run,
            config=config,
            budget=Budget(steps=320),
            resume=True,
        )

    before = RunDir(run).last.read_bytes()
    with pytest.raises(CheckpointError, match="the spec differs"):
        resume(spec="F u & G !g\n")  # another mission with the same number of states
    other = tmp_path / "other"
    other.mkdir()
    with pytest.raises(CheckpointError, match="the map image differs"):
        resume(map_legend=write_map_files(other, open_reach_avoid_labels(), ("g", "u")))
    with pytest.raises(CheckpointError, match=r"config differs.*seed \(run: 3, given: 4\)"):
        resume(config=TINY.replace(seed=4))
    assert RunDir(run).last.read_bytes() == before  # nothing was touched
    assert resume(config=None)["env_steps"] == 320  # None: the run's own config
    # the command line: another --map is one line, exit 1
    spec = tmp_path / "reach.ltl"
    spec.write_text(SPEC)
    other_legend = other / "map.toml"
    args = ["synthesize", str(spec), "--map", str(other_legend), "--out", str(run)]
    rc = main([*args, "--resume", "--steps", "400", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 1 and "the map image differs" in err and err.count("\n") == 1


def test_evaluate_refuses_a_map_changed_since_training(run, legend, capsys):
    image = legend.parent / "map.png"
    bgr = cv2.imread(str(image))
    bgr[0, 0] = bgr[7, 15]  # a goal pixel more: a valid map, not the one trained on
    cv2.imwrite(str(image), bgr)
    assert main(["evaluate", str(run)]) == 1
    assert "changed since" in capsys.readouterr().err


def test_a_stop_signal_in_process_saves_and_later_signals_are_only_noted(legend, tmp_path):
    out = tmp_path / "run"
    previous = signal.getsignal(signal.SIGINT)
    original = ModularDDPG.iterate

    def stop_at_25(self):
        original(self)
        if self.iterations == 25:
            os.kill(os.getpid(), signal.SIGTERM)

    ModularDDPG.iterate = stop_at_25
    try:
        with pytest.raises(Interrupted) as stopped:
            train_reach_avoid(legend, out, 640)
    finally:
        ModularDDPG.iterate = original
    assert stopped.value.signum == signal.SIGTERM
    os.kill(os.getpid(), signal.SIGINT)  # a late Ctrl-C while the program exits: only noted
    stopped.value.restore()
    assert signal.getsignal(signal.SIGINT) is previous
    assert load_checkpoint(RunDir(out).last)["learner"]["counters"][0] == 25


# ----- truthful messages --------------------------------------------------------------------
@pytest.mark.parametrize("diverge_at, kept", [(10, "no checkpoint was saved"), (30, "is kept")])
def test_a_diverged_run_says_what_was_kept(legend, tmp_path, monkeypatch, diverge_at, kept):
    original = ModularDDPG.train_step

    def diverge(self):
        if self.iterations >= diverge_at:
            raise TrainingError("the critic loss of module q0 diverged to nan")
        original(self)

    monkeypatch.setattr(ModularDDPG, "train_step", diverge)
    out = tmp_path / "run"
    with pytest.raises(TrainingError, match=kept) as err:
        train_reach_avoid(legend, out, 640)  # checkpoint_every = 20 iterations
    if diverge_at > 20:
        assert "(iteration 20)" in str(err.value)
        assert load_checkpoint(RunDir(out).last)["learner"]["counters"][0] == 20
    else:
        assert not RunDir(out).last.exists()


# ----- all-or-nothing files -----------------------------------------------------------------
def test_one_atomic_writer_names_the_path_and_leaves_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "a.txt"
    files.write_atomic(target, b"old")
    assert target.stat().st_mode & 0o777 == 0o666 & ~_umask()

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(WriteError, match=rf"cannot write {target}: No space left on device"):
        files.write_atomic(target, b"new")
    assert target.read_bytes() == b"old" and sorted(tmp_path.iterdir()) == [target]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


class _SilentWriter:
    """A VideoWriter on a full disk: it opens, takes the frames and writes nothing."""

    def __init__(self, *args):
        pass

    def isOpened(self):
        return True

    def write(self, frame):
        pass

    def release(self):
        pass


def test_a_failed_video_write_leaves_no_file_and_no_wrote_line(run, tmp_path, monkeypatch, capsys):
    video = tmp_path / "v.mp4"
    png = tmp_path / "p.png"
    assert main(["render", str(run), "-o", str(png), "--video", str(video)]) == 0
    assert cv2.VideoCapture(str(video)).get(cv2.CAP_PROP_FRAME_COUNT) > 1
    assert f"wrote {video}" in capsys.readouterr().out
    video.unlink()
    monkeypatch.setattr(render.cv2, "VideoWriter", _SilentWriter)
    assert main(["render", str(run), "-o", str(png), "--video", str(video)]) == 1
    captured = capsys.readouterr()
    assert f"wrote {video}" not in captured.out
    assert "cannot write" in captured.err and captured.err.count("\n") == 1
    assert not video.exists()
    assert not list(tmp_path.glob(".v.mp4.*"))


# ----- stale temp files, signals ------------------------------------------------------------
def test_stale_temp_files_of_a_killed_write_are_removed_on_resume(run, legend):
    stale = RunDir(run).last.parent / ".last.pt.k1ll3d.tmp"
    stale.write_bytes(b"half a checkpoint")
    stale_json = RunDir(run).root / ".run.json.x.tmp"
    stale_json.write_bytes(b"{")
    train_reach_avoid(legend, run, 320, resume=True)
    assert not stale.exists() and not stale_json.exists()


def _cli_args(tmp_path: Path, legend: Path, out: Path) -> list[str]:
    spec = tmp_path / "reach.ltl"
    spec.write_text(SPEC)
    cfg = tmp_path / "tiny.toml"
    cfg.write_text(
        "hidden = [32, 32]\nlearning_starts = 64\nbatch_size = 32\nlog_every = 5\n"
        "checkpoint_every = 20\n"
    )
    args = ["synthesize", str(spec), "--map", str(legend), "--out", str(out), "--config", str(cfg)]
    return [*args, "--num-envs", "8", "--time", "10m", "--no-progress"]


@pytest.fixture
def handlers():
    """Put the signal handlers back after a test whose CLI call ignored signals on exit."""
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    for s, h in saved.items():
        signal.signal(s, h)


@pytest.mark.parametrize(
    "signals, code, word",
    [((signal.SIGTERM,), 143, "terminated"), ((signal.SIGINT,) * 3, 130, "interrupted")],
)
def test_signals_save_once_and_exit_with_their_code(
    legend, tmp_path, monkeypatch, capsys, handlers, signals, code, word
):
    import ltlsynth.learn.run as run_module

    original, real_save = ModularDDPG.iterate, run_module.save_checkpoint
    saves = []

    def signal_at_25(self):
        original(self)
        if self.iterations == 25:
            for s in signals:
                os.kill(os.getpid(), s)

    def save(path, payload):
        if payload["kind"] == "last" and payload["learner"]["counters"][0] == 25:
            saves.append(path)
            os.kill(os.getpid(), signal.SIGINT)  # impatient: Ctrl-C again during the save
        real_save(path, payload)

    monkeypatch.setattr(ModularDDPG, "iterate", signal_at_25)
    monkeypatch.setattr(run_module, "save_checkpoint", save)
    out = tmp_path / "run"
    assert main(_cli_args(tmp_path, legend, out)) == code
    err = capsys.readouterr().err
    assert err.strip().splitlines()[-1] == f"ltlsynth: {word}"
    assert len(saves) == 1  # saved once, and the repeated signals did not cut it
    state = load_checkpoint(RunDir(out).last)
    assert state["learner"]["counters"][0] == 25
    assert state["metrics_rows"] == RunDir(out).metrics.read_text().count("\n") - 1
    assert not list(RunDir(out).last.parent.glob(".*.tmp"))


def _slow(request) -> bool:
    markexpr = request.config.getoption("-m") or ""
    return "slow" in markexpr and "not slow" not in markexpr


@pytest.mark.slow
def test_three_quick_ctrl_c_in_a_real_process_exit_130_quietly(legend, tmp_path, request):
    """The process end to end (atexit callbacks included); a subprocess with torch takes tens of
    seconds on a busy machine, so it runs under ``-m slow``."""
    if not _slow(request):
        pytest.skip("run with -m slow")
    out = tmp_path / "run"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "ltlsynth", *_cli_args(tmp_path, legend, out)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if RunDir(out).metrics.exists() and RunDir(out).metrics.read_text().count("\n") >= 3:
            break
        time.sleep(0.05)
    for _ in range(3):
        proc.send_signal(signal.SIGINT)
        time.sleep(0.02)
    _, err = proc.communicate(timeout=300)
    text = err.decode()
    assert proc.returncode == 130, text
    assert text.strip() == "ltlsynth: interrupted"  # no 'Exception ignored in atexit callback'
    assert load_checkpoint(RunDir(out).last)["format"] == "ltlsynth-ddpg-2"


def test_diverged_weights_never_overwrite_the_last_good_checkpoint(legend, tmp_path, monkeypatch):
    original = ModularDDPG.iterate

    def poison_at_40(self):  # an update that left NaN weights, not yet seen by a loss
        original(self)
        if self.iterations == 40:
            self.model.critic[0][0].fill_(float("nan"))

    monkeypatch.setattr(ModularDDPG, "iterate", poison_at_40)
    out = tmp_path / "run"
    with pytest.raises(TrainingError, match=r"module q0 are no longer finite.*\(iteration 20\)"):
        train_reach_avoid(legend, out, 640)  # the checkpoint at iteration 40 is not written
    state = load_checkpoint(RunDir(out).last)
    assert state["learner"]["counters"][0] == 20
    assert all(bool(torch.isfinite(p).all()) for p in state["learner"]["model"]["critic"])


def test_env_settings_reach_the_run_from_the_file_and_flags_and_resume_checks_them(
    legend, tmp_path, capsys
):
    spec = tmp_path / "reach.ltl"
    spec.write_text(SPEC)
    settings = tmp_path / "settings.toml"
    settings.write_text(
        "[ddpg]\nnum_envs = 4\nhidden = [8]\nbatch_size = 16\nlearning_starts = 32\n"
        "eval_every = 0\nseed = 3\n[env]\nsuccess_dwell = 4\n"
    )
    out = tmp_path / "run"
    args = ["synthesize", str(spec), "--map", str(legend), "--out", str(out), "--no-progress"]
    assert main([*args, "--config", str(settings), "--disturbance", "0.2", "--steps", "40"]) == 0
    env = json.loads(RunDir(out).info.read_text())["env_config"]
    assert env["disturbance"] == 0.2 and env["success_dwell"] == 4
    assert "[env]" in RunDir(out).config.read_text()  # the run's settings file holds both tables
    capsys.readouterr()
    rc = main([*args, "--resume", "--disturbance", "0.3", "--steps", "80"])
    err = capsys.readouterr().err
    assert rc == 1 and "environment settings differ" in err and "disturbance" in err
    assert main([*args, "--resume", "--steps", "80"]) == 0  # the run's own settings
    assert main([*args, "--resume", "--config", str(RunDir(out).config), "--steps", "120"]) == 0
