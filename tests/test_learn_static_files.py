"""The run folder's static files: a picture that cannot be drawn (Graphviz missing, too large) is a
warning, other failures raise."""

from __future__ import annotations

import pytest
from env_automata import melas_ldba

from ltlsynth.env.config import EnvConfig
from ltlsynth.errors import GraphvizMissingError, PictureError, WriteError
from ltlsynth.learn import run as run_module
from ltlsynth.learn.checkpoint import RunDir
from ltlsynth.learn.config import DDPGConfig


def _write_with_render_failing(tmp_path, monkeypatch, error: Exception) -> RunDir:
    def broken(dot_text: str, path: object) -> None:
        raise error

    monkeypatch.setattr(run_module, "render", broken)
    folder = RunDir(tmp_path / "run")
    run_module._write_static_files(folder, "F t1\n", melas_ldba(), DDPGConfig(), EnvConfig(), {})
    return folder


def test_a_missing_graphviz_is_a_warning_and_the_rest_is_written(tmp_path, monkeypatch) -> None:
    missing = GraphvizMissingError("the Graphviz 'dot' program is not installed")
    with pytest.warns(UserWarning, match="Graphviz 'dot' program is not installed"):
        folder = _write_with_render_failing(tmp_path, monkeypatch, missing)
    assert folder.hoa.exists() and folder.config.exists() and folder.info.exists()
    assert not folder.svg.exists()


def test_any_other_render_failure_raises(tmp_path, monkeypatch) -> None:
    with pytest.raises(WriteError, match="disk full"):
        _write_with_render_failing(tmp_path, monkeypatch, WriteError("disk full"))


def test_a_picture_too_large_to_draw_is_a_warning_and_training_goes_on(
    tmp_path, monkeypatch
) -> None:
    monkeypatch.setattr(run_module, "check_drawable", _refuse)
    with pytest.warns(UserWarning, match="edges are more than"):
        folder = RunDir(tmp_path / "run")
        run_module._write_static_files(
            folder, "F t1\n", melas_ldba(), DDPGConfig(), EnvConfig(), {}
        )
    assert folder.hoa.exists() and folder.config.exists() and not folder.svg.exists()


def _refuse(ldba: object, path: object) -> None:
    raise PictureError(f"cannot draw {path}: 9 edges are more than the 8 Graphviz lays out")
