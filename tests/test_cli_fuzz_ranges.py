"""The declarative ranges of every numeric setting, the memory estimate, one-line warnings, and
the map reader's handling of alpha, grey and 16-bit images and of PNG headers."""

from __future__ import annotations

import dataclasses
import math
import warnings
from pathlib import Path

import cv2
import numpy as np
import pytest
from cli_fuzz_helpers import FUZZ, run
from hypothesis import given
from hypothesis import strategies as st
from learn_fixtures import SPEC, reach_avoid_labels, reach_avoid_ldba, write_map_files

from ltlsynth.cli.messages import one_line, one_line_warnings
from ltlsynth.env.config import ENV_RANGES, EnvConfig
from ltlsynth.env.maps import MapWarning, load_map, png_size
from ltlsynth.errors import ConfigError
from ltlsynth.learn.config import DDPGConfig
from ltlsynth.learn.config_ranges import DDPG_RANGES
from ltlsynth.learn.memory import check_memory, estimate_bytes
from ltlsynth.ranges import Range, numeric_fields

DDPG_FLOATS = [f.name for f in dataclasses.fields(DDPGConfig) if f.type in (float, "float")]
ENV_FLOATS = [f.name for f in dataclasses.fields(EnvConfig) if f.type in (float, "float")]


def test_every_numeric_field_has_a_declared_range() -> None:
    assert sorted(numeric_fields(DDPGConfig())) == sorted(DDPG_RANGES)
    assert set(numeric_fields(EnvConfig(max_steps=5))) == set(ENV_RANGES)


@pytest.mark.parametrize("name", DDPG_FLOATS)
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_no_ddpg_float_may_be_nan_or_infinite(name: str, value: float) -> None:
    with pytest.raises(ConfigError, match=f"{name} must be finite"):
        DDPGConfig(**{name: value})


@pytest.mark.parametrize("name", ENV_FLOATS)
@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_no_env_float_may_be_nan_or_infinite(name: str, value: float) -> None:
    with pytest.raises(ConfigError, match=f"{name} must be finite"):
        EnvConfig(**{name: value})


@FUZZ
@given(name=st.sampled_from(sorted(DDPG_RANGES)), value=st.floats() | st.integers(-(2**70), 2**70))
def test_a_value_is_accepted_exactly_when_its_range_holds(name: str, value: float) -> None:
    field = DDPGConfig.__dataclass_fields__[name]
    if field.type in (int, "int"):
        value = int(value) if math.isfinite(value) else 0
    rng = DDPG_RANGES[name]
    try:
        DDPGConfig(**{name: value})
    except ConfigError as exc:
        assert (
            not rng.contains(value)
            or "explorer_noise_sigma" in str(exc)
            or "buffer_size" in str(exc)
        )
    else:
        assert rng.contains(value)


def test_learning_rates_must_be_positive_and_auto_stays() -> None:
    for lr in (-1.0, 0.0):
        with pytest.raises(ConfigError, match="actor_lr must be in"):
            DDPGConfig(actor_lr=lr, critic_lr=lr)
    cfg = DDPGConfig(gamma=-1.0, reward_scale=-1.0, fourier_features=-1)
    assert cfg.resolved(100.0, 1.0, 100).gamma == pytest.approx(0.98)
    with pytest.raises(ConfigError, match=r"buffer_size .* at least batch_size"):
        DDPGConfig(buffer_size=100, batch_size=256)


def test_range_descriptions() -> None:
    assert Range(0.0, 1.0, open_lo=True).describe() == "in (0, 1]"
    assert Range(1, math.inf).describe() == "at least 1"
    assert Range(0, 16, auto=(-1,)).describe() == "in [0, 16] or -1 (auto)"


def test_the_memory_estimate_names_the_setting() -> None:
    ldba = reach_avoid_ldba()
    small = estimate_bytes(DDPGConfig(), 2, 30, 2)
    assert all(v > 0 for v in small.values()) and sum(small.values()) < 2**30
    with pytest.raises(ConfigError, match=r"^hidden = 50000,50000 needs too much memory"):
        check_memory(DDPGConfig(hidden=(50000, 50000)), ldba, available=2**34)
    with pytest.raises(ConfigError, match=r"^buffer_size = 1000000000 needs"):
        check_memory(DDPGConfig(buffer_size=10**9), ldba, available=2**34)
    with pytest.raises(ConfigError, match=r"^num_envs = 16000000 needs"):
        check_memory(DDPGConfig(num_envs=16_000_000), ldba, available=2**34)
    check_memory(DDPGConfig(), ldba, available=2**34)


def test_a_map_warning_is_one_clean_line_once(tmp_path, capsys, monkeypatch) -> None:
    legend = write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"))
    spec = tmp_path / "g.ltl"
    spec.write_text("F g\n")  # u is bound but not used: MapWarning from the CLI and the env
    monkeypatch.setattr("ltlsynth.learn.run.synthesize", _stop)
    code, _, err = run(capsys, "synthesize", spec, "--map", legend, "--out", tmp_path / "r")
    assert code == 1
    lines = err.splitlines()
    assert lines[0] == f"ltlsynth: warning: {legend}: label 'u' is not used by the formula"
    assert len(lines) == 2 and lines[1] == "ltlsynth: error: stopped before training"


def _stop(**kwargs: object) -> None:
    from ltlsynth.env.product import ProductEnv
    from ltlsynth.errors import LtlsynthError

    ProductEnv(kwargs["ldba"], kwargs["lmap"], num_envs=1)  # warns again about label u
    raise LtlsynthError("stopped before training")


def test_one_line_helpers() -> None:
    assert one_line("a\nb\tc×") == "a\\nb\\tc×"
    with one_line_warnings():
        warnings.warn("twice", MapWarning, stacklevel=1)


# -- the map reader ----------------------------------------------------------------------------


def test_png_size_reads_the_header(tmp_path) -> None:
    cv2.imwrite(str(tmp_path / "x.png"), np.zeros((7, 11, 3), np.uint8))
    assert png_size((tmp_path / "x.png").read_bytes()[:24]) == (11, 7)
    assert png_size(b"GIF89a" + b"\0" * 18) is None


@pytest.mark.parametrize("kind", ["grey", "grey16", "bgr16", "bgra"])
def test_other_image_kinds_label_as_the_rgb_original(tmp_path, kind: str) -> None:
    legend = write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"))
    expected = load_map(legend).labels
    bgr = cv2.imread(str(tmp_path / "map.png"))
    if kind.startswith("grey"):
        grey = bgr[:, :, 1]
        img = grey.astype(np.uint16) * 257 if kind == "grey16" else grey
        cv2.imwrite(str(tmp_path / "map.png"), img)
        text = legend.read_text().replace("#28c828", "#c8c8c8").replace("#c82828", "#282828")
        legend.write_text(text)
    elif kind == "bgr16":
        cv2.imwrite(str(tmp_path / "map.png"), bgr.astype(np.uint16) * 257)
    else:
        cv2.imwrite(
            str(tmp_path / "map.png"), np.dstack([bgr, np.full(bgr.shape[:2], 255, np.uint8)])
        )
    lmap = load_map(legend)
    assert lmap.labels.dtype == np.uint8
    assert np.array_equal(lmap.labels, expected)


def test_spec_text_kept_in_the_run_folder_has_unix_newlines(tmp_path: Path) -> None:
    from ltlsynth.cli.specs import universal_newlines

    assert universal_newlines("# c\rF a\r\nG b\n") == "# c\nF a\nG b\n"
    assert SPEC.endswith("\n")


def test_a_map_too_large_to_train_on_is_refused_up_front() -> None:
    from learn_fixtures import make_map

    lmap = make_map(np.zeros((2000, 2000), np.uint8), ("g", "u"))
    cfg = DDPGConfig()
    with pytest.raises(ConfigError, match=r"^the map map.toml \(2,000 × 2,000 px\) needs too much"):
        check_memory(cfg, reach_avoid_ldba(), lmap, available=2**30)
    assert check_memory(cfg.replace(guide_share=0.0), reach_avoid_ldba(), lmap, available=2**30)


def test_an_image_too_large_for_memory_is_refused_before_labelling(tmp_path, capsys, monkeypatch):
    legend = write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"))
    monkeypatch.setattr("ltlsynth.env.maps.available_bytes", lambda: 1000)
    code, _, err = run(capsys, "map", "stats", legend)
    assert code == 1 and err.startswith("ltlsynth: error: ") and len(err.splitlines()) == 1
    assert "(20 × 20 px) needs about" in err and "scale it down" in err
