"""The run folder's static files: a missing Graphviz is a warning, other failures raise."""

from __future__ import annotations

import pytest
from env_automata import melas_ldba

from ltlsynth.env.config import EnvConfig
from ltlsynth.errors import GraphvizMissingError, WriteError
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
