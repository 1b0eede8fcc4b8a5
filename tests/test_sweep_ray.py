"""``ltlsynth sweep`` on a local two-worker Ray, as a user runs it (a subprocess): a worker killed
mid-training is retried from its checkpoint and both runs finish with their table written;
Ctrl-C stops the workers, keeps every checkpoint and exits 130, and the same command resumes.

The dev extra installs Ray (pyproject.toml); the tests skip only where it is not installed.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from sweep_fixtures import tiny_mission

pytest.importorskip("ray", reason="Ray is not installed (pip install 'ltlsynth[ray]')")

ROOT = Path(__file__).parents[1]
WAIT_S = 300.0
"""Longest wait for a sweep step: on a quiet machine the whole test takes about half a minute,
on a shared, loaded one starting Ray and torch can take minutes."""


def _default_sigint() -> None:
    """In the child: Ctrl-C as in a terminal (a test process may ignore SIGINT, and an ignored
    signal stays ignored in the programs it starts)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@contextmanager
def sweep(folder: Path, out: Path, *extra: str) -> Iterator[subprocess.Popen[str]]:
    """``ltlsynth sweep`` of the tiny mission, seeds 0 and 1, on two local workers; killed (its
    process group) if it is still running when the block ends."""
    spec, legend, config = tiny_mission(folder)
    cmd = [sys.executable, "-m", "ltlsynth", "sweep", str(spec), "--map", str(legend)]
    cmd += ["--config", str(config), "--seeds", "0,1", "--workers", "2", "--out", str(out)]
    cmd += ["--grid-size", "200", "--no-progress", *extra]
    env = {**os.environ, "PYTHONPATH": str(ROOT), "RAY_USAGE_STATS_ENABLED": "0"}
    proc = subprocess.Popen(
        cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True, preexec_fn=_default_sigint,
    )  # fmt: skip
    try:
        yield proc
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def wait_for(what: str, done: Callable[[], bool], proc: subprocess.Popen[str]) -> None:
    deadline = time.monotonic() + WAIT_S
    while not done():
        if proc.poll() is not None:
            out, err = proc.communicate()
            pytest.fail(f"the sweep ended (exit {proc.returncode}) before {what}: {out}{err}")
        if time.monotonic() > deadline:
            pytest.fail(f"no {what} after {WAIT_S:.0f} s")
        time.sleep(0.1)


def checkpointed(out: Path, *names: str) -> Callable[[], bool]:
    return lambda: all((out / n / "checkpoints" / "last.pt").is_file() for n in names)


def worker_pid(out: Path, name: str) -> int:
    """The pid of the worker training ``name``, from the first line its task logged."""
    match = re.search(r"pid (\d+): training", (out / f"{name}.log").read_text())
    assert match, (out / f"{name}.log").read_text()
    return int(match.group(1))


def finish(proc: subprocess.Popen[str]) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=WAIT_S)
    return proc.returncode, out, err


def runs(out: Path) -> dict[str, dict]:
    return {r["name"]: r for r in json.loads((out / "sweep.json").read_text())["runs"]}


def test_a_killed_worker_is_retried_from_its_checkpoint_and_both_runs_finish(tmp_path):
    out = tmp_path / "out"
    # 2,400 rover-steps (a few seconds) whatever the machine's speed: the kill lands mid-run
    with sweep(tmp_path / "m", out, "--steps", "2400", "--until", "off") as proc:
        wait_for("checkpoints of both runs", checkpointed(out, "ra-s0", "ra-s1"), proc)
        os.kill(worker_pid(out, "ra-s0"), signal.SIGKILL)
        code, stdout, err = finish(proc)
    assert code == 0, err
    got = runs(out)
    assert {n: r["status"] for n, r in got.items()} == {"ra-s0": "ok", "ra-s1": "ok"}, got
    assert got["ra-s0"]["resumed"] and not got["ra-s1"]["resumed"]
    assert "resuming after" in (out / "ra-s0.log").read_text()
    assert (out / "ra-s0" / "eval.json").is_file() and (out / "ra-s1" / "eval.json").is_file()
    assert "| ra | 2/2 |" in stdout and "| ra | 2/2 |" in (out / "sweep.md").read_text()
    assert len([ln for ln in err.splitlines() if re.match(r"\[\d/2 ", ln)]) == 2, err  # one a run


def test_ctrl_c_keeps_every_checkpoint_and_the_same_command_resumes(tmp_path):
    out = tmp_path / "out"
    with sweep(tmp_path / "m", out, "--time", "5m", "--until", "off") as proc:  # never ends alone
        wait_for("checkpoints of both runs", checkpointed(out, "ra-s0", "ra-s1"), proc)
        os.killpg(proc.pid, signal.SIGINT)  # what Ctrl-C in the terminal sends
        code, _, err = finish(proc)
    assert code == 130, err
    assert err.splitlines()[-1] == "ltlsynth: interrupted", err
    assert {r["status"] for r in runs(out).values()} == {"interrupted"}
    assert checkpointed(out, "ra-s0", "ra-s1")()
    with sweep(tmp_path / "m", out, "--time", "2s") as proc:
        code, _, err = finish(proc)
    assert code == 0, err
    got = runs(out)
    assert all(r["status"] == "ok" and r["resumed"] for r in got.values()), got
