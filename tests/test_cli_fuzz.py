"""Hostile inputs to the CLI, driven in-process through ``main(argv)``: malformed formula files,
legends, images, config files and numeric flags. Every one ends in exit 0 (a legitimate input)
or exit 1 with one ``ltlsynth: error:`` line — never an internal error (exit 3) — and leaves the
files that existed before as they were. Deterministic (``derandomize``) and a few seconds each.
"""

from __future__ import annotations

import struct
import tempfile
import zlib
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest
from cli_fuzz_helpers import (
    FUZZ,
    assert_clean,
    assert_refused,
    assert_unchanged,
    run,
    snapshot,
    toml_doc,
)
from hypothesis import given
from hypothesis import strategies as st
from learn_fixtures import SPEC, reach_avoid_labels, write_map_files

from ltlsynth.env.maps import TOP_KEYS
from ltlsynth.learn.config import DDPGConfig

BASE_LEGEND: dict[str, Any] = {
    "image": "map.png",
    "width": 20,
    "height": 20.0,
    "step_length": 1.5,
    "max_steps": 60,
    "start": {"kind": "region", "region": [0.5, 0.5, 6.0, 19.5]},
    "labels": {"g": {"colour": "#28c828"}, "u": {"colour": "#c82828"}},
}
"""The legend ``write_map_files`` writes for the reach-avoid map, as a table to mutate."""

scalars = st.one_of(
    st.booleans(),
    st.integers(-(2**70), 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
)
values = st.recursive(
    scalars,
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3)
    ),
    max_leaves=6,
)


@pytest.fixture(scope="module")
def map_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("map")
    write_map_files(folder, reach_avoid_labels(), ("g", "u"))
    (folder / "reach.ltl").write_text(SPEC)
    return folder


def _workdir(map_dir: Path) -> tempfile.TemporaryDirectory[str]:
    """A fresh folder holding a copy of the map's image (one per example)."""
    tmp = tempfile.TemporaryDirectory()
    (Path(tmp.name) / "map.png").write_bytes((map_dir / "map.png").read_bytes())
    return tmp


# -- formula files -------------------------------------------------------------------------

ltl_text = st.text(alphabet=st.sampled_from(list("aFGXUWRM!&|-<>()[]#01tu \n\r\t\"'")), max_size=40)


@FUZZ
@given(data=st.one_of(ltl_text.map(str.encode), st.binary(max_size=60)))
def test_formula_files(capsys, data: bytes) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "m.ltl"
        spec.write_bytes(data)
        code, _, err = run(capsys, "parse", spec)
        assert code in (0, 1), err
        if code == 1:  # SpecError: a first line, then source line, caret, expected and a hint
            assert err.startswith(f"ltlsynth: error: {spec}") and len(err.splitlines()) <= 5, err
        assert spec.read_bytes() == data


def test_a_cr_only_spec_file_reads_as_lines(tmp_path, capsys) -> None:
    spec = tmp_path / "cr.ltl"
    spec.write_bytes(b"# a comment\rF a\r")
    code, out, err = run(capsys, "parse", spec)
    assert (code, out, err) == (0, run(capsys, "parse", "-e", "F a")[1], "")
    spec.write_bytes(b"# a comment\r\nF a & G !b\r\n")
    assert run(capsys, "parse", spec)[1] == run(capsys, "parse", "-e", "F a & G !b")[1]


# -- legends ---------------------------------------------------------------------------------


@FUZZ
@given(
    key=st.sampled_from([*TOP_KEYS, "bogus", "labels.g.colour", "labels.g.tolerance", "start.at"]),
    value=values,
)
def test_legend_with_one_value_replaced(capsys, map_dir: Path, key: str, value: Any) -> None:
    legend: dict[str, Any] = {
        **BASE_LEGEND,
        "start": dict(BASE_LEGEND["start"]),
        "labels": {k: dict(v) for k, v in BASE_LEGEND["labels"].items()},
    }
    path = key.split(".")
    table = legend
    for part in path[:-1]:
        table = table[part]
    table[path[-1]] = value
    with _workdir(map_dir) as tmp:
        toml = Path(tmp) / "map.toml"
        toml.write_text(toml_doc(legend), encoding="utf-8")
        before = snapshot(Path(tmp))
        code, _, err = run(capsys, "map", "stats", toml)
        assert_clean(code, err)
        assert_unchanged(before, Path(tmp))


@FUZZ
@given(data=st.binary(max_size=120))
def test_legend_of_random_bytes(capsys, map_dir: Path, data: bytes) -> None:
    with _workdir(map_dir) as tmp:
        toml = Path(tmp) / "map.toml"
        toml.write_bytes(data)
        code, _, err = run(capsys, "map", "stats", toml)
        assert_refused(code, err, str(toml))


def test_a_legend_that_is_not_utf8(tmp_path, capsys, map_dir: Path) -> None:
    toml = tmp_path / "map.toml"
    toml.write_bytes((map_dir / "map.toml").read_bytes() + b"# caf\xe9\n")
    assert_refused(*run(capsys, "map", "stats", toml)[::2], "not UTF-8")


def test_absurd_extents_are_refused(tmp_path, capsys, map_dir: Path) -> None:
    (tmp_path / "map.png").write_bytes((map_dir / "map.png").read_bytes())
    for key, value in [("width", 1.7e308), ("height", 1e-9), ("step_length", 1e12)]:
        toml = tmp_path / "map.toml"
        toml.write_text(toml_doc({**BASE_LEGEND, key: value}))
        assert_refused(*run(capsys, "map", "stats", toml)[::2], repr(key), "out of range")


# -- images ------------------------------------------------------------------------------------


def _png_header(width: int, height: int) -> bytes:
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    crc = struct.pack(">I", zlib.crc32(b"IHDR" + ihdr))
    return b"\x89PNG\r\n\x1a\n" + struct.pack(">I", len(ihdr)) + b"IHDR" + ihdr + crc


def _map_stats_of_image(capsys, map_dir: Path, image: bytes) -> tuple[int, str]:
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "map.png").write_bytes(image)
        toml = Path(tmp) / "map.toml"
        toml.write_text(toml_doc(BASE_LEGEND))
        code, _, err = run(capsys, "map", "stats", toml)
        assert (Path(tmp) / "map.png").read_bytes() == image
        return code, err


@FUZZ
@given(cut=st.integers(0, 400))
def test_truncated_images(capsys, map_dir: Path, cut: int) -> None:
    png = (map_dir / "map.png").read_bytes()
    code, err = _map_stats_of_image(capsys, map_dir, png[:cut])
    if cut >= len(png) - 12:  # only the IEND trailer is missing: every pixel is there
        assert_clean(code, err)
    else:
        assert_refused(code, err, "map.png")


@FUZZ
@given(data=st.binary(max_size=200))
def test_random_bytes_as_image(capsys, map_dir: Path, data: bytes) -> None:
    assert_clean(*_map_stats_of_image(capsys, map_dir, data))


@FUZZ
@given(width=st.integers(0, 2**31 - 1), height=st.integers(0, 2**31 - 1))
def test_png_headers_of_any_size(capsys, map_dir: Path, width: int, height: int) -> None:
    code, err = _map_stats_of_image(capsys, map_dir, _png_header(width, height) + b"\0" * 32)
    assert_refused(code, err, "map.png")


@FUZZ
@given(
    rows=st.integers(1, 4),
    cols=st.integers(1, 4),
    channels=st.sampled_from([1, 3, 4]),
    seed=st.integers(0, 2**16),
)
def test_small_images_of_any_kind(capsys, map_dir, rows, cols, channels, seed) -> None:
    rng = np.random.default_rng(seed)
    palette = np.array([[40, 200, 40, 255], [200, 40, 40, 255], [230, 230, 230, 0]], np.uint8)
    img = palette[rng.integers(0, 3, (rows, cols))][:, :, [2, 1, 0, 3]][:, :, :channels]
    ok, data = cv2.imencode(".png", img)
    assert ok
    assert_clean(*_map_stats_of_image(capsys, map_dir, data.tobytes()))


def test_transparent_pixels_are_unlabelled(tmp_path, capsys, map_dir: Path) -> None:
    bgr = cv2.imread(str(map_dir / "map.png"))
    alpha = np.full(bgr.shape[:2], 255, np.uint8)
    alpha[:, 14:] = 0  # the goal g lies in columns 14..18: all of it transparent
    cv2.imwrite(str(tmp_path / "map.png"), np.dstack([bgr, alpha]))
    toml = tmp_path / "map.toml"
    toml.write_text(toml_doc(BASE_LEGEND))
    assert_refused(*run(capsys, "map", "stats", toml)[::2], "labels.g", "occurs on no pixel")
    alpha[:, 14:] = 255
    alpha[0:5, 9:11] = 0  # the top of the unsafe wall u (rows 0..12, columns 9..10)
    cv2.imwrite(str(tmp_path / "map.png"), np.dstack([bgr, alpha]))
    code, out, err = run(capsys, "map", "stats", toml)
    assert (code, err) == (0, "")
    u_row = next(line for line in out.splitlines() if line.startswith("u "))
    assert u_row.split()[3] == str(26 - 10)


# -- config files --------------------------------------------------------------------------

FIELDS = [f for f in DDPGConfig.__dataclass_fields__]


@pytest.fixture
def no_training(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """Replace training by a stub that records its config: these tests check the inputs."""
    calls: list[Any] = []

    def fake(**kwargs: Any) -> dict[str, Any]:
        calls.append(kwargs["config"])
        return {
            "episodes": 0, "env_steps": 0, "grad_steps": 0, "wall_s": 0.0,
            "success_rate_last_100": 0.0, "furthest_state": 0, "until": None,
            "greedy_checks": False, "best_score": 0.0, "eval_starts": 0, "best_source": "",
        }  # fmt: skip

    monkeypatch.setattr("ltlsynth.learn.run.synthesize", fake)
    return calls


@FUZZ
@given(table=st.dictionaries(st.sampled_from([*FIELDS, "bogus"]), values, min_size=1, max_size=3))
def test_config_files(capsys, map_dir: Path, no_training: list[Any], table: dict) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / "c.toml"
        cfg.write_text(toml_doc(table))
        code, _, err = run(
            capsys, "synthesize", map_dir / "reach.ltl", "--map", map_dir / "map.toml",
            "--config", cfg, "--out", Path(tmp) / "run", "--steps", "10", "--no-progress",
        )  # fmt: skip
        assert_clean(code, err)
        if code == 1:
            assert str(cfg) in err or "memory" in err, err


@pytest.mark.parametrize(
    "line",
    [
        "noise_sigma = nan", "ou_theta = inf", "heading_drift = nan", "explorer_noise_sigma = -inf",
        "actor_lr = -1.0", "critic_lr = 0.0", "tau = nan", "gamma = inf", "buffer_size = 10",
        "seed = -1", "seed = 18446744073709551616", "hidden = [50000, 50000]", "actor_lr = 1e400",
        'batch_size = "256"', "num_envs = 1000000000", "reward_scale = -2.0", "gamma = 1.5",
    ],
)  # fmt: skip
def test_bad_config_values(tmp_path, capsys, map_dir, no_training, line: str) -> None:
    cfg = tmp_path / "c.toml"
    cfg.write_text(line + "\n")
    code, _, err = run(
        capsys, "synthesize", map_dir / "reach.ltl", "--map", map_dir / "map.toml",
        "--config", cfg, "--out", tmp_path / "run", "--steps", "10",
    )  # fmt: skip
    assert_refused(code, err, line.split()[0])
    assert no_training == [] and not (tmp_path / "run").exists()


@pytest.mark.parametrize("line", ["gamma = -1", "reward_scale = -1", "fourier_features = -1"])
def test_automatic_settings_stay_accepted(tmp_path, capsys, map_dir, no_training, line) -> None:
    cfg = tmp_path / "c.toml"
    cfg.write_text(line + "\n")
    code, _, err = run(
        capsys, "synthesize", map_dir / "reach.ltl", "--map", map_dir / "map.toml",
        "--config", cfg, "--out", tmp_path / "run", "--steps", "10",
    )  # fmt: skip
    assert code == 0, err
    assert len(no_training) == 1


# -- numeric flags ---------------------------------------------------------------------------

FLAGS = ["--seed", "--num-envs", "--threads", "--max-states", "--steps", "--episodes"]
numbers = st.one_of(
    st.integers(-(2**70), 2**70).map(str),
    st.sampled_from(["-1", "0", "1", "2", str(2**32), str(2**64), "1" * 25, "nan", "1e3", ""]),
)


@FUZZ
@given(flag=st.sampled_from(FLAGS), value=numbers)
def test_numeric_flags_of_synthesize(capsys, map_dir, no_training, flag: str, value: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        budget = [] if flag in ("--steps", "--episodes") else ["--steps", "10"]
        code, _, err = run(
            capsys, "synthesize", map_dir / "reach.ltl", "--map", map_dir / "map.toml",
            "--out", Path(tmp) / "run", f"{flag}={value}", *budget,
        )  # fmt: skip
        if code == 2:  # argparse: not a whole number
            assert "invalid int value" in err
            return
        assert_clean(code, err)


@FUZZ
@given(value=st.one_of(st.lists(st.integers(-5, 2**20), min_size=0, max_size=4), st.just([])))
def test_hidden_widths(capsys, map_dir, no_training, value: list[int]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        code, _, err = run(
            capsys, "synthesize", map_dir / "reach.ltl", "--map", map_dir / "map.toml",
            "--out", Path(tmp) / "run", "--steps", "10", f"--hidden={','.join(map(str, value))}",
        )  # fmt: skip
        assert_clean(code, err)
        if code == 1:
            assert "hidden" in err, err
