"""DOT pictures: structure of the text, determinism, rendering and its errors."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from automata_handmade import fg_ldba, melas_ldba, plain_automaton

from ltlsynth.automata.io import dot as dot_module
from ltlsynth.automata.io.dot import PALETTE, check_drawable, render, to_dot
from ltlsynth.errors import AutomatonError, GraphvizMissingError, PictureError

has_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed")


def test_melas_picture() -> None:
    text = to_dot(melas_ldba(), name="melas")
    assert text.startswith('digraph "melas" {\n')
    assert "  __init0 -> 1;\n" in text
    assert f'0 [label="q0", shape=doublecircle, style="filled", fillcolor="{PALETTE[0]}"];' in text
    assert '3 [label="q3", style="filled", fillcolor="#d9d9d9"' in text  # the sink, grey
    assert '1 -> 1 [label="!t1 & !t2 & !u"];' in text
    assert '1 -> 3 [label="t2 | u", color="#7f7f7f"];' in text
    assert "subgraph cluster_qd {" in text and "cluster_qn" not in text  # Q_N is empty
    assert "cluster_legend" not in text  # one accepting set: no legend
    assert to_dot(melas_ldba(), name="melas") == text


def test_ldba_with_epsilon_two_sets_and_unicode() -> None:
    text = to_dot(fg_ldba(), style="unicode")
    assert "subgraph cluster_qn {" in text and "subgraph cluster_qd {" in text
    assert '0 -> 1 [label="ε", style=dashed];' in text
    assert '0 -> 2 [label="ε", style=dashed];' in text
    colours = f"{PALETTE[0]}:{PALETTE[1]}"
    expected = '1 [label="q1\\nF1,F2", tooltip="always a", shape=doublecircle, style="wedged", '
    assert f'{expected}fillcolor="{colours}"];' in text
    assert "subgraph cluster_legend {" in text and "__F2 [shape=box" in text
    assert '1 -> 3 [label="¬a"' in text
    assert '0 -> 0 [label="⊤"];' in text


def test_plain_automaton_and_explicit_sinks() -> None:
    text = to_dot(plain_automaton(), sinks=[2])
    assert "cluster" not in text
    assert "__init0 -> 0;" in text and "__init1 -> 2;" in text
    assert '2 [label="q2", style="filled", fillcolor="#d9d9d9"' in text


@has_dot
@pytest.mark.parametrize("ext", ["svg", "png", "pdf"])
def test_render_formats(tmp_path: Path, ext: str) -> None:
    out = render(to_dot(melas_ldba()), tmp_path / "sub" / f"melas.{ext}")
    data = out.read_bytes()
    magic = {"svg": b"<svg", "png": b"\x89PNG", "pdf": b"%PDF"}[ext]
    assert magic in data[:400]
    assert [p.name for p in out.parent.iterdir()] == [f"melas.{ext}"]  # no temp file left


def test_render_unknown_extension(tmp_path: Path) -> None:
    with pytest.raises(AutomatonError, match=r"unknown picture format '\.gif'"):
        render("digraph {}", tmp_path / "x.gif")


def test_render_without_graphviz(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(dot_module.shutil, "which", lambda name: None)
    with pytest.raises(GraphvizMissingError, match="Graphviz 'dot' program is not installed"):
        render(to_dot(melas_ldba()), tmp_path / "x.svg")
    assert not list(tmp_path.iterdir())


def test_a_layout_past_the_time_limit_is_refused_and_writes_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def slow(args: list[str], **kwargs: object) -> None:
        assert kwargs["timeout"] == dot_module.RENDER_SECONDS
        raise subprocess.TimeoutExpired(args, dot_module.RENDER_SECONDS)

    monkeypatch.setattr(dot_module.shutil, "which", lambda name: "/usr/bin/dot")
    monkeypatch.setattr(dot_module.subprocess, "run", slow)
    with pytest.raises(
        PictureError, match=r"did not lay out .*x\.svg.* within 60 s; write a \.dot"
    ):
        render(to_dot(melas_ldba()), tmp_path / "x.svg")
    assert not list(tmp_path.iterdir())


def test_a_picture_past_the_edge_limit_is_refused_before_its_dot_text(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    ldba = melas_ldba()  # 9 edges
    check_drawable(ldba, tmp_path / "x.svg")
    check_drawable(ldba.automaton, tmp_path / "x.svg")
    monkeypatch.setattr(dot_module, "PICTURE_EDGES", 8)
    with pytest.raises(PictureError, match=r"cannot draw .*x\.svg: 9 edges are more than the 8"):
        check_drawable(ldba, tmp_path / "x.svg")
