"""HOA missions through the CLI: ``compile m.hoa`` prints and writes what ``compile m.ltl`` does,
stdin works, every bad file is one error line naming it (fuzzed), and ``synthesize`` trains a
few hundred steps on an automaton, refusing propositions the map lacks as for a formula."""

from __future__ import annotations

import io
import json
import re
import tempfile
from pathlib import Path

import pytest
from cli_fuzz_helpers import FUZZ, assert_clean, assert_refused, run
from hypothesis import given
from hypothesis import strategies as st
from learn_fixtures import SPEC, reach_avoid_labels, write_map_files
from test_hoa_mission import MELAS_BY_HAND, NOT_LD

from ltlsynth.learn.checkpoint import RunDir

ROOT = Path(__file__).resolve().parents[1]

REACH_AVOID = """HOA: v1
name: "F g & G !u, by hand"
States: 2
Start: 0
AP: 2 "g" "u"
acc-name: Buchi
Acceptance: 1 Inf(0)
--BODY--
State: 0 "reach g"
[!0&!1] 0
[0&!1] 1
State: 1 "avoid u" {0}
[!1] 1
--END--
"""
"""The reach-avoid mission of ``learn_fixtures`` as a state-based Büchi automaton."""

_ROWS = re.compile(r"^(normalized|GBA states|time) .*\n|^wrote .*\n", re.MULTILINE)


def _comparable(summary: str) -> str:
    """A summary without the rows that say how it was made (and without the files written)."""
    return _ROWS.sub("", summary)


@pytest.mark.parametrize("extra", [[], ["--exclusive", "all"]])
def test_compile_of_our_own_hoa_prints_and_writes_the_same(capsys, tmp_path, extra) -> None:
    spec = ROOT / "specs" / "melas.ltl"
    first = [tmp_path / f"a.{ext}" for ext in ("hoa", "dot", "json")]
    code, out_ltl, err = run(
        capsys, "compile", spec, *extra, *[x for p in first for x in ("-o", p)]
    )
    assert code == 0, err
    second = [tmp_path / f"b.{ext}" for ext in ("hoa", "dot", "json")]
    code, out_hoa, err = run(capsys, "compile", first[0], *[x for p in second for x in ("-o", p)])
    assert code == 0, err
    assert _comparable(out_hoa) == _comparable(out_ltl)
    for a, b in zip(first[:2], second[:2], strict=True):
        assert a.read_bytes() == b.read_bytes(), a.suffix
    one, two = (json.loads(p.read_text()) for p in (first[2], second[2]))
    for key in ("states", "edges", "q_n", "epsilon", "sink_states", "subtasks", "formula"):
        assert one[key] == two[key], key


def test_compile_reads_an_automaton_from_stdin(capsys, monkeypatch) -> None:
    monkeypatch.setattr("sys.stdin", io.TextIOWrapper(io.BytesIO(MELAS_BY_HAND.encode())))
    code, out, err = run(capsys, "compile", "-", "--exclusive", "all")
    assert code == 0, err
    assert "LDBA states     4 (|Q_N| = 0, |Q_D| = 4)" in out
    assert 'q1 "wait for t2"' in out or '"wait for t2"' in out


@pytest.mark.parametrize(
    ("text", "needles"),
    [
        (
            NOT_LD,
            [
                "bad.hoa: the automaton is not limit-deterministic",
                "two successors on the letters of a",
            ],
        ),
        (
            NOT_LD.replace("Acceptance: 1 Inf(0)", "Acceptance: 1 Fin(0)"),
            ["bad.hoa:5:15: acceptance condition 'Fin(0)' is not (generalized) Büchi"],
        ),
        (NOT_LD.replace("[0] 1", "[0] 7"), ["bad.hoa:9:5: target state 7 out of range"]),
        (NOT_LD.replace('AP: 1 "a"', 'AP: 2 "a"'), ["bad.hoa:4:5: AP: declares 2"]),
        ("HOA: v1\nStates: 1\n", ["bad.hoa:3:1: expected a header item or --BODY--"]),
        (
            NOT_LD.replace(
                "Acceptance:", "ltlsynth-epsilon: 0 1\nltlsynth-own-edges: 2 1\nAcceptance:"
            ),
            ["bad.hoa: ltlsynth-epsilon: needs ltlsynth-q_n: as well"],
        ),
    ],
)
def test_a_bad_automaton_is_one_error_line(capsys, tmp_path, text, needles) -> None:
    path = tmp_path / "bad.hoa"
    path.write_text(text)
    code, out, err = run(capsys, "compile", path, "-o", tmp_path / "x.hoa")
    assert_refused(code, err, *[n.replace("bad.hoa", str(path)) for n in needles])
    assert out == "" and not (tmp_path / "x.hoa").exists()


_PIECES = ["[", "]", "{0}", "{", "State:", "Start:", "--END--", "--BODY--", "&", "!", "t", "9"]


@FUZZ
@given(
    cuts=st.lists(st.tuples(st.integers(0, len(MELAS_BY_HAND)), st.integers(0, 6)), max_size=3),
    inserts=st.lists(
        st.tuples(st.integers(0, len(MELAS_BY_HAND)), st.sampled_from(_PIECES)), max_size=3
    ),
)
def test_mutated_hoa_missions_are_accepted_or_one_error_line(capsys, cuts, inserts) -> None:
    text = MELAS_BY_HAND
    for pos, piece in inserts:
        text = text[:pos] + piece + text[pos:]
    for pos, length in cuts:
        text = text[:pos] + text[pos + length :]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.hoa"
        path.write_text(text)
        code, _, err = run(capsys, "compile", path, "--exclusive", "all")
        assert_clean(code, err)
        if code == 1:
            assert str(path) in err, err


@FUZZ
@given(data=st.binary(max_size=80))
def test_random_bytes_as_an_hoa_mission(capsys, data: bytes) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "m.hoa"
        path.write_bytes(b"HOA: v1\n" + data)
        code, _, err = run(capsys, "compile", path)
        assert_clean(code, err)
        if code == 1:
            assert str(path) in err, err


def test_synthesize_trains_on_an_hoa_mission(capsys, tmp_path) -> None:
    legend = write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"))
    mission = tmp_path / "reach.hoa"
    mission.write_text(REACH_AVOID)
    cfg = tmp_path / "tiny.toml"
    cfg.write_text("hidden = [32, 32]\nlearning_starts = 64\nbatch_size = 32\nlog_every = 5\n")
    out = tmp_path / "run"
    code, stdout, err = run(
        capsys,
        "synthesize",
        mission,
        "--map",
        legend,
        "--out",
        out,
        "--steps",
        "240",
        "--config",
        cfg,
        "--num-envs",
        "8",
        "--no-progress",
    )
    assert code == 0, err
    assert "trained" in stdout and "run folder" in stdout
    run_dir = RunDir(out)
    assert run_dir.spec_hoa.read_text() == REACH_AVOID and not run_dir.spec.exists()
    assert run_dir.last.is_file()
    code, stdout, err = run(capsys, "evaluate", out, "--starts", "random:5", "--json")
    assert code == 0 and json.loads(stdout)["trials"] == 5, err


def test_a_proposition_the_map_lacks_is_the_same_error_as_for_a_formula(capsys, tmp_path) -> None:
    legend = write_map_files(tmp_path, reach_avoid_labels(), ("g", "u"))
    formula = tmp_path / "m.ltl"
    formula.write_text(SPEC.replace("u", "x"))
    automaton = tmp_path / "m.hoa"
    automaton.write_text(REACH_AVOID.replace('"u"', '"x"'))
    errors = []
    for spec in (formula, automaton):
        code, _, err = run(capsys, "synthesize", spec, "--map", legend, "--steps", "8")
        assert_refused(code, err, "the formula's proposition 'x' is bound by no label")
        errors.append(err)
    assert errors[0] == errors[1]
