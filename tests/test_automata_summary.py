"""The compile summary: fields, sub-tasks, the exclusivity note, text and JSON renderings."""

from __future__ import annotations

import json

from automata_handmade import fake_translation, fg_ldba, melas_ldba

from ltlsynth.automata.io.summary import EXCLUSIVE_NOTE, Exit, summarize
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA


def test_melas_summary_fields() -> None:
    s = summarize(fake_translation(melas_ldba()))
    assert (s.states, s.edges, s.accepting_sets, s.letters) == (4, 9, 1, 4)
    assert (s.q_n, s.q_d, s.sink_states, s.epsilon) == ((), (0, 1, 2, 3), (3,), ())
    assert s.exclusive == ("t1", "t2", "u") and s.notes == ()
    assert [t.state for t in s.subtasks] == [0, 1, 2]  # the sink trains no module
    wait_t1 = s.subtasks[1]
    assert wait_t1.initial and wait_t1.stay == "!t1 & !t2 & !u"
    assert wait_t1.exits == (Exit("t1", 2), Exit("t2 | u", 3, sink=True))
    assert s.timings == (("tableau", 0.001), ("ldba", 0.002))
    assert abs(s.total_seconds - 0.003) < 1e-12


def test_epsilon_exits_and_names() -> None:
    s = summarize(fake_translation(fg_ldba()), style="unicode")
    wait = s.subtasks[0]
    assert wait.part == "Q_N" and wait.stay == "⊤"
    assert wait.exits == (Exit("ε", 1, epsilon=True), Exit("ε", 2, epsilon=True))
    assert s.subtasks[1].accepting == (1, 2)
    assert not s.deterministic
    text = s.to_text(unicode=True)
    assert '  q1 "always a" (Q_D, accepting F1,F2): stays on a\n      ¬a → q3 (sink)\n' in text
    assert "ε-edges         2: q0 → q1, q0 → q2\n" in text


def test_note_without_exclusive_labels() -> None:
    a = Alphabet.of(["p", "q"])
    aut = Automaton.build(a, 1, [0], [(0, 0, a.true)], [[0]])
    s = summarize(fake_translation(LDBA(aut, frozenset(), frozenset({0}), frozenset())))
    assert s.notes == (EXCLUSIVE_NOTE.format(n=2),)
    assert "48 for the 12-target Victoria" in s.notes[0]
    assert " ".join(s.to_text().split("\nnote: ")[1].split()) == s.notes[0]


def test_json_and_text() -> None:
    s = summarize(fake_translation(melas_ldba()))
    d = json.loads(s.to_json())
    for key in (
        "formula",
        "states",
        "edges",
        "accepting_sets",
        "q_n_size",
        "q_d_size",
        "epsilon_edges",
        "sink_states",
        "subtasks",
        "modules",
        "timings",
        "total_seconds",
    ):
        assert key in d
    assert d["modules"] == 3 and d["q_d_size"] == 4 and d["sink_states"] == [3]
    assert d["subtasks"][1]["exits"][1] == {
        "guard": "t2 | u",
        "target": 3,
        "epsilon": False,
        "sink": True,
    }
    assert "time" not in s.to_text(times=False)
    assert "time            0.003 s (tableau 0.001 s, ldba 0.002 s)\n" in s.to_text()


def _chain_translation(n: int):
    """``p0 U p1 U … U p(n-1)``: n states, each with an exit into every later state."""
    from ltlsynth.automata.translate import translate
    from ltlsynth.logic.parser import parse

    return translate(parse(" U ".join(f"p{i}" for i in range(n))))


def test_listing_stops_after_the_listed_exits_and_counts_the_rest() -> None:
    tr = _chain_translation(8)
    whole = summarize(tr)
    every = [len(t.exits) for t in whole.subtasks]
    assert whole.unlisted_exits == 0 and whole.modules == len(whole.subtasks) == 8
    assert "not listed" not in whole.to_text()
    for listed in (0, 1, every[0], every[0] + 2, sum(every) - 1, sum(every), sum(every) + 5):
        s = summarize(tr, listed=listed)
        shown = [len(t.exits) for t in s.subtasks]
        assert sum(shown) == min(listed, sum(every))
        assert (
            s.unlisted_exits
            == sum(every) - sum(shown)
            == sum(t.unlisted for t in s.subtasks) + sum(every[len(shown) :])
        )
        assert s.modules == 8  # counted whether listed or not
        for t, w in zip(s.subtasks, whole.subtasks, strict=False):
            assert t.exits == w.exits[: len(t.exits)] and t.stay == w.stay  # a prefix, in order
        text = s.to_text()
        assert ("not listed" in text) == (len(s.subtasks) < 8 or s.unlisted_exits > 0)
        if s.unlisted_exits:
            assert f"{s.unlisted_exits:,} exits in all not listed" in text
        cut = [t for t in s.subtasks if t.unlisted]
        assert all(f"      … {t.unlisted:,} more exits\n" in text for t in cut)


def test_listing_formats_only_what_it_lists(monkeypatch) -> None:
    import ltlsynth.automata.io.summary as summary_module

    tr = _chain_translation(30)  # 465 exits
    calls = []
    real = summary_module.format_guard
    monkeypatch.setattr(summary_module, "format_guard", lambda *a: calls.append(1) or real(*a))
    summarize(tr, listed=10)
    assert len(calls) <= 10 + 2  # the exits, and the stays of the one or two states listed
