"""Hostile output paths and run folders: every command that writes refuses a directory, a missing
parent, an unsupported extension or an unwritable place up front, in one line and before any
work; a write that fails late (full or read-only file system) names the path and loses nothing
already there; a hand-edited run.json or metrics.csv is one line naming the file."""

from __future__ import annotations

import errno
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import pytest
from cli_fuzz_helpers import FUZZ, assert_clean, assert_refused, assert_unchanged, run, snapshot
from hypothesis import given
from hypothesis import strategies as st
from learn_fixtures import SPEC, reach_avoid_labels, train_reach_avoid, write_map_files

from ltlsynth.cli.outputs import FIGURE_FORMATS, IMAGE_FORMATS, output_dir, output_file
from ltlsynth.errors import LtlsynthError


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run folder of a 160-step training on the reach-avoid map."""
    folder = tmp_path_factory.mktemp("trained")
    legend = write_map_files(folder, reach_avoid_labels(), ("g", "u"))
    (folder / "reach.ltl").write_text(SPEC)
    train_reach_avoid(legend, folder / "run", 160)
    return folder


def _commands(trained: Path, out: str) -> dict[str, list[Any]]:
    return {
        "map show": ["map", "show", trained / "map.toml", "-o", out],
        "compile": ["compile", "-e", "F a", "-o", out],
        "plot": ["plot", trained / "run", "-o", out],
        "render": ["render", trained / "run", "--start", "3,10", "-o", out],
    }


BAD_PATHS = {
    "a directory": ("{tmp}", "is a directory"),
    "a trailing slash": ("{tmp}/new/", "is a directory"),
    "a missing parent": ("{tmp}/no/such/x.png", "does not exist"),
    "a file as parent": ("{tmp}/file.txt/x.png", "is not a directory"),
    "no extension": ("{tmp}/x", "no extension"),
    "an unsupported extension": ("{tmp}/x.txt", "'.txt'"),
    "/dev/full": ("/dev/full", ""),
    "/proc": ("/proc/x.png", "/proc/x.png"),
    "an empty name": ("", ""),
}


@pytest.mark.parametrize("command", ["map show", "compile", "plot", "render"])
@pytest.mark.parametrize("kind", list(BAD_PATHS))
def test_bad_output_paths(tmp_path, capsys, trained: Path, command: str, kind: str) -> None:
    (tmp_path / "file.txt").write_text("keep me\n")
    text, needle = BAD_PATHS[kind]
    out = text.format(tmp=tmp_path)
    if command == "compile" and out.endswith(".png"):
        out = out[:-4] + ".hoa"
        needle = needle.replace(".png", ".hoa")
    before, run_before = snapshot(tmp_path), snapshot(trained)
    code, _, err = run(capsys, *_commands(trained, out)[command])
    assert_refused(code, err, needle)
    assert_unchanged(before, tmp_path)
    assert_unchanged(run_before, trained)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


@pytest.mark.parametrize("reason", [errno.ENOSPC, errno.EROFS])
@pytest.mark.parametrize("command", ["map show", "compile", "plot", "render"])
def test_a_failed_write_keeps_the_old_file(tmp_path, capsys, monkeypatch, trained, command, reason):
    target = tmp_path / ("old.hoa" if command == "compile" else "old.png")
    target.write_bytes(b"the previous picture")
    before = snapshot(tmp_path)

    def refuse(*args: Any, **kwargs: Any) -> None:
        raise OSError(reason, os.strerror(reason))

    monkeypatch.setattr(os, "replace", refuse)
    code, _, err = run(capsys, *_commands(trained, str(target))[command])
    assert_refused(code, err, f"cannot write {target}", os.strerror(reason))
    assert_unchanged(before, tmp_path)


@pytest.mark.parametrize(
    ("out", "needle"),
    [("{tmp}/spec.ltl", "not a directory"), ("/proc/run", "/proc/run"), ("", "empty")],
)
def test_bad_run_folders_for_synthesize(tmp_path, capsys, trained, out: str, needle: str) -> None:
    spec = tmp_path / "spec.ltl"
    spec.write_text(SPEC)
    before = snapshot(tmp_path)
    code, _, err = run(
        capsys, "synthesize", spec, "--map", trained / "map.toml",
        "--out", out.format(tmp=tmp_path), "--steps", "8", "--num-envs", "2", "--no-progress",
    )  # fmt: skip
    assert_refused(code, err, needle)
    assert_unchanged(before, tmp_path)


def test_video_needs_mp4(tmp_path, capsys, trained) -> None:
    code, _, err = run(
        capsys, "render", trained / "run", "--start", "3,10", "-o", tmp_path / "p.png",
        "--video", tmp_path / "p.avi",
    )  # fmt: skip
    assert_refused(code, err, "--video", ".mp4")
    assert not list(tmp_path.iterdir())


def test_output_helpers_accept_good_paths(tmp_path) -> None:
    for formats in (IMAGE_FORMATS, FIGURE_FORMATS):
        for ext in formats:
            assert output_file(tmp_path / f"x.{ext.upper()}", formats, "-o").parent == tmp_path
    assert output_dir(tmp_path / "new" / "run", "--out") == tmp_path / "new" / "run"
    with pytest.raises(LtlsynthError, match="not a directory"):
        output_dir(Path("/dev/null/run"), "--out")


# -- run folders: run.json -----------------------------------------------------------------

json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**70), 2**70) | st.floats() | st.text(max_size=6),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=6,
)


def _copy_run(trained: Path, tmp: str) -> Path:
    dst = Path(tmp) / "run"
    shutil.copytree(trained / "run", dst)
    return dst


@FUZZ
@given(
    edit=st.one_of(
        st.binary(max_size=40),
        json_values.map(lambda v: json.dumps(v).encode()),
        st.tuples(st.sampled_from(["map", "env_config", "algo", "seed"]), json_values),
        st.tuples(
            st.sampled_from(["r_pos", "r_neg", "max_steps", "success_dwell", "bogus"]), json_values
        ),
    )
)
def test_hand_edited_run_json(capsys, trained: Path, edit: Any) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = _copy_run(trained, tmp)
        info = json.loads((run_dir / "run.json").read_text())
        if isinstance(edit, bytes):
            data = edit
        elif edit[0] in info:
            info[edit[0]] = edit[1]
            data = json.dumps(info).encode()
        else:
            info["env_config"][edit[0]] = edit[1]
            data = json.dumps(info).encode()
        (run_dir / "run.json").write_bytes(data)
        before = {k: v for k, v in snapshot(run_dir).items() if k != "eval.json"}
        code, _, err = run(capsys, "evaluate", run_dir, "--starts", "random:4")
        assert_clean(code, err)
        if code == 1:
            assert "run.json" in err or "legend" in err or "map" in err, err
        assert_unchanged(before, run_dir)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        (b"[1, 2]", "expected a JSON object, got list"),
        (b"", "empty file"),
        (b"\xff\xfe{}", "not UTF-8"),
        (b"{", "not valid JSON"),
        (b"{}", "missing key 'map'"),
        (b'{"map": 3}', "'map' must be a path"),
        (b'{"map": "m.toml", "env_config": []}', "'env_config' must be an object"),
        (b'{"map": "m.toml", "env_config": {"r_pos": "1"}}', "'env_config.r_pos': expected float"),
        (b'{"map": "m.toml", "env_config": {"r_neg": 1.0}}', "r_neg must be negative"),
        (b'{"map": "m.toml", "env_config": {"speed": 1}}', "unknown config key 'env_config.speed'"),
    ],
)
@pytest.mark.parametrize("command", ["evaluate", "render", "plot"])
def test_run_json_errors_name_the_file(tmp_path, capsys, trained, text, needle, command) -> None:
    run_dir = _copy_run(trained, str(tmp_path))
    (run_dir / "run.json").write_bytes(text)
    before = snapshot(tmp_path)
    extra = ["-o", str(tmp_path / "p.png")] if command != "evaluate" else []
    code, _, err = run(capsys, command, run_dir, *extra)
    assert_refused(code, err, str(run_dir / "run.json"), needle)
    assert_unchanged(before, tmp_path)


# -- run folders: metrics.csv ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("edit", "code", "needle"),
    [
        (lambda t: "", 1, "no metrics rows"),
        (lambda t: t.split("\n")[0] + "\n", 1, "no metrics rows"),
        (lambda t: t.replace("env_steps", "steps", 1), 1, "no 'env_steps' column"),
        (lambda t: t.replace("mean_return", "mean_ret", 1), 0, "no column 'mean_return'"),
        (lambda t: t.replace("success_rate,", "", 1), 0, "no column 'success_rate'"),
        (lambda t: t.replace(",0.", ",nan,", 3), 0, ""),
        (lambda t: t + "1,2,3\n", 0, ""),
        (lambda t: t + "x,\x00\n", 0, ""),
        (lambda t: t.replace(",", ",inf,", 5), 0, ""),
        (lambda t: t.encode("utf-8") + b"\xff", 1, "not UTF-8"),
    ],
)
def test_hand_edited_metrics_csv(tmp_path, capsys, trained, edit, code, needle) -> None:
    run_dir = _copy_run(trained, str(tmp_path))
    metrics = run_dir / "metrics.csv"
    new = edit(metrics.read_text())
    metrics.write_bytes(new if isinstance(new, bytes) else new.encode())
    before = snapshot(tmp_path)
    got, _, err = run(capsys, "plot", run_dir, "-o", tmp_path / "c.png")
    if code == 1:
        assert_refused(got, err, str(metrics), needle)
        assert not (tmp_path / "c.png").exists()
    else:
        assert_clean(got, err, allowed=(0,))
        assert needle in err
        assert (tmp_path / "c.png").stat().st_size > 0
    assert_unchanged(before, tmp_path)


@FUZZ
@given(data=st.binary(max_size=300))
def test_metrics_csv_of_random_bytes(capsys, trained: Path, data: bytes) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = _copy_run(trained, tmp)
        (run_dir / "metrics.csv").write_bytes(data)
        code, _, err = run(capsys, "plot", run_dir, "-o", Path(tmp) / "c.png")
        assert_clean(code, err)


@FUZZ
@given(
    seed=st.integers(-(2**70), 2**70),
    runs=st.one_of(st.integers(-5, 40), st.integers(10**6 + 1, 2**40)),
)
def test_numeric_flags_of_evaluate(capsys, trained: Path, seed: int, runs: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = _copy_run(trained, tmp)
        code, _, err = run(
            capsys, "evaluate", run_dir, "--starts", "3,10", "--runs", str(min(runs, 10**9)),
            "--seed", str(seed),
        )  # fmt: skip
        if 0 <= seed < 2**32 and 1 <= runs <= 40:
            assert code == 0, err
        else:
            assert_clean(code, err)
