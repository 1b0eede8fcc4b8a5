"""``ltlsynth compile``: summary text (golden), --json, every -o format, exit codes."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from automata_specs import SPEC_NAMES, SPECS, VARIANTS, check_golden, golden_name, translate_module

from ltlsynth.automata.io.hoa import from_hoa
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.cli.main import main
from ltlsynth.errors import AutomatonError


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["compile", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def _without_times(text: str) -> str:
    return re.sub(r"^time .*\n", "", text, flags=re.MULTILINE)


# -- usage errors (no translation needed) ----------------------------------------------


def test_unknown_output_extension_is_refused_in_one_line(capsys, tmp_path: Path) -> None:
    code, out, err = run(capsys, "-e", "F a", "-o", str(tmp_path / "x.gif"))
    assert code == 1 and out == "" and len(err.strip().splitlines()) == 1
    assert "unsupported output format (extension '.gif')" in err
    assert ".svg, .png, .pdf, .dot, .hoa, .json" in err
    assert not list(tmp_path.iterdir())


def test_spec_or_formula_is_required(capsys) -> None:
    code, _, err = run(capsys)
    assert code == 2 and "SPEC" in err
    code, _, err = run(capsys, "specs/melas.ltl", "-e", "F a")
    assert code == 2 and "not allowed with" in err


def test_max_states_must_be_positive(capsys) -> None:
    code, _, err = run(capsys, "-e", "F a", "--max-states", "0")
    assert code == 2 and "must be at least 1" in err


# -- with the translation ---------------------------------------------------------------


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", SPEC_NAMES)
def test_summary_golden(capsys, name: str, variant: str) -> None:
    translate_module()
    extra = ["--exclusive", "all"] if variant == "exclusive" else []
    code, out, err = run(capsys, str(SPECS / f"{name}.ltl"), *extra)
    assert code == 0, err
    assert re.search(r"^time +\d+\.\d{3} s", out, flags=re.MULTILINE)
    check_golden(golden_name(name, variant, "txt"), _without_times(out))


def test_json_summary(capsys) -> None:
    translate_module()
    code, out, _ = run(capsys, str(SPECS / "melas.ltl"), "--exclusive", "all", "--json")
    assert code == 0
    d = json.loads(out)
    for key in (
        "formula", "states", "edges", "accepting_sets", "q_n_size", "q_d_size",
        "epsilon_edges", "sink_states", "subtasks", "timings", "total_seconds", "notes",
    ):  # fmt: skip
        assert key in d, key
    assert d["exclusive"] == ["t1", "t2", "u"] and d["notes"] == []
    assert d["modules"] == len(d["subtasks"]) == d["states"] - len(d["sink_states"])


def test_every_output_format(capsys, tmp_path: Path) -> None:
    translate_module()
    files = [tmp_path / f"melas.{ext}" for ext in ("svg", "png", "pdf", "dot", "hoa", "json")]
    argv = [str(SPECS / "melas.ltl"), "--exclusive", "t1,t2,u", "--unicode"]
    for f in files:
        argv += ["-o", str(f)]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    for f in files:
        assert f.stat().st_size > 0 and f"wrote {f}" in out
    assert files[0].read_bytes().lstrip().startswith((b"<?xml", b"<svg"))
    assert files[1].read_bytes().startswith(b"\x89PNG")
    assert files[2].read_bytes().startswith(b"%PDF")
    assert files[3].read_text().startswith("digraph ")
    back = from_hoa(files[4].read_text(), str(files[4]))
    assert isinstance(back, LDBA) and back.alphabet.exclusive == frozenset({"t1", "t2", "u"})
    assert json.loads(files[5].read_text())["states"] == back.num_states
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(f.name for f in files)


def test_note_when_exclusive_is_not_used(capsys) -> None:
    translate_module()
    code, out, _ = run(capsys, "-e", "F(t1 & F t2)")
    assert code == 0 and "note: without --exclusive" in out


def test_a_map_declares_exclusive_its_labels_that_share_no_pixel(capsys, tmp_path: Path) -> None:
    import cv2
    import numpy as np

    rgb = np.zeros((4, 6, 3), np.uint8)
    rgb[0, :2], rgb[1, :2], rgb[2, :2] = (200, 0, 0), (0, 0, 200), (0, 200, 0)
    cv2.imwrite(str(tmp_path / "m.png"), rgb[:, :, ::-1])
    (tmp_path / "m.toml").write_text(
        'image = "m.png"\nwidth = 6\nheight = 4\nstep_length = 1\n[labels]\n'
        'u = { colour = "#c80000" }\nb = { colour = "#0000c8" }\n'
        's = { colours = ["#00c800", "#0000c8"] }\n'  # s also on b's pixels
    )
    code, out, _ = run(capsys, "-e", "F(b & s) & G !u", "--map", str(tmp_path / "m.toml"))
    assert code == 0 and re.search(r"^exclusive +u$", out, re.MULTILINE)
    assert "note: without --exclusive" not in out  # the map decided
    code, out, _ = run(capsys, "-e", "F(b & s)", "--map", str(tmp_path / "m.toml"))
    assert code == 0 and re.search(r"^exclusive +\(none\)$", out, re.MULTILINE)
    assert "note: without --exclusive" not in out
    code, out, err = run(capsys, "-e", "F zz", "--map", str(tmp_path / "m.toml"))
    assert code == 1 and "'zz' is bound by no label" in err


def test_a_letter_count_past_a_billion_is_a_power_of_two(capsys) -> None:
    translate_module()
    many = " | ".join(f"p{i}" for i in range(40))
    code, out, _ = run(capsys, "-e", many)
    assert code == 0 and re.search(r"^letters +2\^40$", out, re.MULTILINE)
    exclusive = ",".join(f"p{i}" for i in range(6))
    code, out, _ = run(capsys, "-e", many, "--exclusive", exclusive)
    assert code == 0 and re.search(r"^letters +7 × 2\^34$", out, re.MULTILINE)
    code, out, _ = run(capsys, "-e", many, "--exclusive", "all")
    assert code == 0 and re.search(r"^letters +41$", out, re.MULTILINE)
    code, out, _ = run(capsys, "-e", many, "--json")
    assert json.loads(out)["letters"] == 2**40  # the JSON keeps the number


def test_map_and_exclusive_are_one_choice(capsys) -> None:
    code, _, err = run(capsys, "-e", "F a", "--map", "m.toml", "--exclusive", "all")
    assert code == 2 and "not allowed with" in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["-e", "F (a &"], "<-e>:1:"),
        (["-e", "F a", "--map", "no/such/map.toml"], "no/such/map.toml"),
        (["no/such/file.ltl"], "no/such/file.ltl: no such file"),
        (["-e", "F a", "--exclusive", "a,zz"], "--exclusive names zz, not a proposition"),
        (["-e", "F a", "--exclusive", ","], "--exclusive needs proposition names"),
    ],
)
def test_user_errors_exit_1(capsys, argv: list[str], message: str) -> None:
    translate_module()
    code, out, err = run(capsys, *argv)
    assert code == 1 and out == ""
    assert err.startswith("ltlsynth: error: ") and message in err
    assert "Traceback" not in err


def test_max_states_stops_a_blow_up(capsys) -> None:
    translate_module()
    code, _, err = run(capsys, str(SPECS / "victoria.ltl"), "--max-states", "3")
    assert code == 1 and err.startswith("ltlsynth: error: ")


def test_ctrl_c_during_translation(capsys, tmp_path: Path, monkeypatch) -> None:
    mod = translate_module()

    def interrupted(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(mod, "translate", interrupted)
    code, out, err = run(capsys, "-e", "F a", "-o", str(tmp_path / "a.hoa"))
    assert code == 130 and out == "" and "interrupted" in err
    assert not list(tmp_path.iterdir())


def test_an_interrupted_command_gives_ctrl_c_back(capsys, tmp_path: Path, monkeypatch) -> None:
    """After an interrupted in-process command, SIGINT and SIGTERM have their old handlers
    again: a program (or test) that runs several commands can still be stopped."""
    import signal

    mod = translate_module()

    def interrupted(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(mod, "translate", interrupted)
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    code, _, _ = run(capsys, "-e", "F a")
    assert code == 130
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before


def test_files_already_written_survive_a_later_error(capsys, tmp_path: Path, monkeypatch) -> None:
    translate_module()
    import ltlsynth.automata.io.dot as dot

    def broken(*args: object, **kwargs: object) -> None:
        raise AutomatonError("the Graphviz 'dot' program is not installed")

    monkeypatch.setattr(dot, "render", broken)
    first, second = tmp_path / "a.hoa", tmp_path / "b.svg"
    code, _, err = run(capsys, "-e", "F a", "-o", str(first), "-o", str(second))
    assert code == 1 and "Graphviz" in err
    assert first.read_text().startswith("HOA: v1") and not second.exists()


def test_the_table_lists_a_large_automaton_in_part_and_the_json_wholly(
    capsys, tmp_path: Path, monkeypatch
) -> None:
    import ltlsynth.automata.io.summary as summary_module

    monkeypatch.setattr(summary_module, "LISTED_EXITS", 12)
    chain = " U ".join(f"p{i}" for i in range(10))  # 10 modules, 54 exits (sinks included)
    out_json = tmp_path / "chain.json"
    code, out, err = run(capsys, "-e", chain, "-o", str(out_json))
    assert code == 0, err
    whole = json.loads(out_json.read_text())
    assert whole["modules"] == len(whole["subtasks"]) == 10 and whole["unlisted_exits"] == 0
    exits = sum(len(t["exits"]) for t in whole["subtasks"])
    assert exits == whole["edges"] - 11 == 54  # all but the 10 stays and the sink's loop
    assert out.count(" -> ") == 12 and "sub-tasks: 10 modules" in out
    assert re.search(rf"… \d+ more sub-tasks and {exits - 12} exits in all not listed \(-o", out)
    code, out, err = run(capsys, "-e", chain, "--json")
    assert code == 0 and json.loads(out)["unlisted_exits"] == 0


def test_the_table_stops_listing_when_its_guards_fill_the_text_budget(capsys, monkeypatch) -> None:
    import ltlsynth.automata.io.summary as summary_module

    monkeypatch.setattr(summary_module, "LISTED_CHARS", 60)
    chain = " U ".join(f"p{i}" for i in range(10))  # q0's exits: one literal longer each
    code, out, err = run(capsys, "-e", chain)
    assert code == 0, err
    guards = re.findall(r"^      (.+) -> q\d+", out, re.MULTILINE)
    assert sum(map(len, guards[:-1])) < 60 <= sum(map(len, guards))  # the last one overran
    assert len(guards) == 3 and "      … 7 more exits" in out
    assert "… 9 more sub-tasks and 51 exits in all not listed" in out


def test_a_picture_too_large_to_draw_is_one_error_and_keeps_what_was_written(
    capsys, tmp_path: Path, monkeypatch
) -> None:
    import ltlsynth.automata.io.dot as dot_module

    monkeypatch.setattr(dot_module, "PICTURE_EDGES", 5)
    hoa, svg = tmp_path / "m.hoa", tmp_path / "m.svg"
    code, out, err = run(capsys, str(SPECS / "melas.ltl"), "-o", str(hoa), "-o", str(svg))
    assert code == 1 and out == ""
    assert err.count("\n") == 1 and "edges are more than the 5 Graphviz lays out" in err
    assert "write a .dot or .hoa file instead" in err
    assert from_hoa(hoa.read_text()).num_states > 0 and not svg.exists()


def _equivalence_chain(levels: int) -> str:
    text = "q"
    for i in range(levels):
        text = f"(p{i % 5} <-> {text})"
    return text


@pytest.mark.parametrize(
    "wrap",
    ["{}", "G{}", "F{}", "X{}", "GF{}", "FG{}", "{} U r", "{} U (r & G s)", "G(r -> X{})"],
)
def test_a_formula_whose_text_doubles_per_level_compiles(capsys, tmp_path: Path, wrap: str) -> None:
    """A 40-level <-> chain: its negation normal form is 160 nodes whose text holds 2^40
    copies of q. Every printed form (summary, state names, HOA, DOT, JSON) is cut or
    made from the formula as written, so none is built in full."""
    from ltlsynth.automata.io.summary import FORMULA_CHARS

    formula = wrap.format(_equivalence_chain(40))
    outputs = [tmp_path / f"m.{ext}" for ext in ("hoa", "dot", "json")]
    code, out, err = run(capsys, "-e", formula, *(x for p in outputs for x in ("-o", str(p))))
    assert code == 0, err
    (normalized,) = (line for line in out.splitlines() if line.startswith("normalized"))
    assert FORMULA_CHARS < len(normalized) < FORMULA_CHARS + 100
    assert normalized.endswith(" characters)")
    assert all(p.stat().st_size < 10 * FORMULA_CHARS for p in outputs)


def test_the_console_script_exits_with_the_code_of_the_command(tmp_path: Path) -> None:
    """``python -m ltlsynth`` (and the ``ltlsynth`` script, the same ``entry``): the code of
    the command, its output flushed, after freezing the heap against the last collection."""
    import subprocess
    import sys

    ok = subprocess.run(
        [sys.executable, "-m", "ltlsynth", "compile", "-e", "F a", "-o", str(tmp_path / "a.hoa")],
        capture_output=True,
        text=True,
        check=False,
    )
    assert ok.returncode == 0 and "LDBA states" in ok.stdout
    assert (tmp_path / "a.hoa").read_text().startswith("HOA: v1")
    bad = subprocess.run(
        [sys.executable, "-m", "ltlsynth", "compile", "-e", "F ("],
        capture_output=True,
        text=True,
        check=False,
    )
    assert (bad.returncode, bad.stdout) == (1, "") and bad.stderr.startswith("ltlsynth: error:")
