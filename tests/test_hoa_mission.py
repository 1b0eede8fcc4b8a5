"""An HOA automaton as a mission (``automata.hoa_mission``): our own files come back as they
were, Spot's reference automata and hand-written ones (transition-based, generalized, an
Owl-style jump) become complete LDBAs with their language, the others are refused with why."""

from __future__ import annotations

from pathlib import Path

import pytest
from automata_handmade import random_lassos

from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.hoa_mission import hoa_mission, hoa_propositions
from ltlsynth.automata.io.hoa import from_hoa, looks_like_hoa, to_hoa
from ltlsynth.automata.translate import translate
from ltlsynth.errors import AutomatonError
from ltlsynth.logic.parser import parse
from ltlsynth.logic.semantics import satisfies

REF = Path(__file__).resolve().parents[2] / "shared" / "ref"
needs_ref = pytest.mark.skipif(not REF.is_dir(), reason="../shared/ref is not available")

MELAS = "F(t1 & F t2) & G(t2 -> G t2) & G(u -> G u)"

MELAS_BY_HAND = """HOA: v1
name: "Melas, by hand"
States: 3
Start: 0
AP: 3 "t1" "t2" "u"
acc-name: Buchi
Acceptance: 1 Inf(0)
--BODY--
State: 0 "wait for t1"
[!0&!1&!2] 0
[0&!1&!2] 1
State: 1 "wait for t2"
[!1&!2] 1
[!0&1&!2] 2 {0}
State: 2 "stay on t2"
[!0&1&!2] 2 {0}
--END--
"""
"""The paper's Fig. 3 written as LCRL users do: transition-based, no sink, two-letter moves left
out (over 2^AP: the exclusivity is in the labels)."""

OWL_FG = """HOA: v1
tool: "owl ltl2ldba"
name: "F G a"
States: 2
Start: 0
AP: 1 "a"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels trans-acc semi-deterministic
--BODY--
State: 0
[t] 0
[0] 1
State: 1
[0] 1 {0}
--END--
"""
"""``F G a`` as Owl writes an LDBA: the jump is a second, non-deterministic edge on ``a``."""

GF_TWO_SETS = """HOA: v1
States: 1
Start: 0
AP: 2 "a" "b"
acc-name: generalized-Buchi 2
Acceptance: 2 Inf(0)&Inf(1)
--BODY--
State: 0
[0&1] 0 {0 1}
[0&!1] 0 {0}
[!0&1] 0 {1}
[!0&!1] 0
--END--
"""
"""``G F a & G F b`` as Spot's ``ltl2tgba`` writes it: one state, two transition marks."""

NOT_LD = """HOA: v1
States: 2
Start: 0
AP: 1 "a"
Acceptance: 1 Inf(0)
--BODY--
State: 0 {0}
[t] 0
[0] 1
State: 1
[t] 0
--END--
"""
"""Accepting state 0 guesses on ``a``: not limit-deterministic."""


def _agree(a, b, aps: list[str], exclusive: bool = False) -> bool:
    return all(
        accepts(a, w) == accepts(b, w) for w in random_lassos(aps, 150, 7, exclusive=exclusive)
    )


@pytest.mark.parametrize("exclusive", [False, True])
def test_our_own_hoa_comes_back_as_the_same_ldba(exclusive: bool) -> None:
    ldba = translate(parse(MELAS), exclusive="all" if exclusive else ()).ldba
    text = to_hoa(ldba, name=MELAS)
    mission = hoa_mission(text, "m.hoa")
    assert mission.ldba == ldba and mission.formula == MELAS
    assert to_hoa(mission.ldba, name=MELAS) == text


def test_our_hoa_without_our_headers_has_the_same_language() -> None:
    ldba = translate(parse(MELAS), exclusive="all").ldba
    plain = "".join(
        line for line in to_hoa(ldba).splitlines(True) if not line.startswith("ltlsynth-")
    )
    mission = hoa_mission(plain, "plain.hoa", exclusive="all")
    assert mission.ldba.num_states == ldba.num_states == 4
    assert _agree(mission.ldba.automaton, ldba.automaton, ["t1", "t2", "u"], exclusive=True)


def test_melas_by_hand_is_the_papers_automaton() -> None:
    mission = hoa_mission(MELAS_BY_HAND, "melas.hoa", exclusive="all")
    ldba = mission.ldba
    assert ldba.num_states == 4 and not ldba.q_n and len(ldba.sinks) == 1
    assert mission.formula == "Melas, by hand"
    names = set(ldba.automaton.names)
    assert {"wait for t1", "wait for t2", "stay on t2"} <= names
    ours = translate(parse(MELAS), exclusive="all").ldba
    assert _agree(ldba.automaton, ours.automaton, ["t1", "t2", "u"], exclusive=True)


def test_an_owl_style_jump_becomes_an_epsilon_jump() -> None:
    ldba = hoa_mission(OWL_FG, "fg.hoa").ldba
    aut = ldba.automaton
    assert ldba.num_states == 3 and len(aut.epsilon) == 1 and len(ldba.q_n) == 1
    (src, dst), (wait,) = aut.epsilon[0], ldba.q_n
    assert src == wait == ldba.initial and dst in ldba.acceptance[0]
    fga = parse("F G a")
    assert all(accepts(aut, w) == satisfies(fga, w) for w in random_lassos(["a"], 150, 3))


def test_generalized_transition_based_keeps_two_sets() -> None:
    ldba = hoa_mission(GF_TWO_SETS, "gf.hoa").ldba
    assert len(ldba.acceptance) == 2 and not ldba.automaton.epsilon
    gfab = parse("G F a & G F b")
    words = random_lassos(["a", "b"], 150, 5)
    assert all(accepts(ldba.automaton, w) == satisfies(gfab, w) for w in words)


def test_not_limit_deterministic_is_refused_with_the_states_and_letters() -> None:
    with pytest.raises(AutomatonError) as exc:
        hoa_mission(NOT_LD, "gfa.hoa")
    message = str(exc.value)
    assert message.startswith("gfa.hoa: the automaton is not limit-deterministic: ")
    assert (
        "accepting HOA state 0 (in F1) has two successors on the letters of a "
        "(HOA state 0 and HOA state 1)" in message
    )


def test_several_start_states_become_one_choice() -> None:
    text = OWL_FG.replace("Start: 0", "Start: 0\nStart: 1").replace("States: 2", "States: 3")
    text = text.replace("--END--", "State: 2\n[!0] 2 {0}\n--END--").replace("Start: 1", "Start: 2")
    ldba = hoa_mission(text, "two.hoa").ldba
    fga_or_gna = parse("F G a | G !a")
    words = random_lassos(["a"], 150, 2)
    assert all(accepts(ldba.automaton, w) == satisfies(fga_or_gna, w) for w in words)


@pytest.mark.parametrize(
    ("acceptance", "name"),
    [
        ("2 Fin(0) & Inf(1)", "Rabin 1"),
        ("1 Fin(0)", "co-Buchi"),
        ("3 Inf(0) | (Fin(1) & Inf(2))", "parity min even 3"),
        ("2 Inf(0) | Inf(1)", "generalized-co-Buchi 2"),
    ],
)
def test_other_acceptance_conditions_are_refused(acceptance: str, name: str) -> None:
    text = GF_TWO_SETS.replace("acc-name: generalized-Buchi 2", f"acc-name: {name}")
    text = text.replace("Acceptance: 2 Inf(0)&Inf(1)", f"Acceptance: {acceptance}")
    with pytest.raises(AutomatonError, match=r"^x\.hoa:\d+:\d+: acceptance condition .* is not"):
        hoa_mission(text, "x.hoa")


def test_exclusive_names_must_be_propositions() -> None:
    with pytest.raises(AutomatonError, match="--exclusive names z"):
        hoa_mission(GF_TWO_SETS, "gf.hoa", exclusive="a,z")
    assert hoa_propositions(GF_TWO_SETS, "gf.hoa") == ("a", "b")


def test_hoa_is_recognised_by_its_header() -> None:
    assert looks_like_hoa("\n /* Owl */ HOA: v1\n")
    assert not looks_like_hoa("F a # HOA: v1") and not looks_like_hoa("")


@needs_ref
def test_spot_reference_automata_are_accepted_or_refused_with_a_reason() -> None:
    refused = []
    files = sorted((REF / "hoa").glob("*.hoa"))[::8] + sorted((REF / "paper").glob("*.hoa"))
    for path in files:
        text = path.read_text()
        spot = from_hoa(text, str(path))
        try:
            mission = hoa_mission(text, str(path))
        except AutomatonError as exc:
            assert "is not limit-deterministic: accepting HOA state" in str(exc)
            assert "has two successors on" in str(exc)
            refused.append(path.name)
            continue
        ldba = mission.ldba
        assert ldba.automaton.is_complete
        assert _agree(ldba.automaton, spot, list(spot.alphabet.aps)), path
    assert 0 < len(refused) < len(files) // 4, refused


@needs_ref
def test_the_papers_missions_from_spot_have_their_minimal_size() -> None:
    for name, states in (("melas", 4), ("victoria", 14), ("sequential", 4)):
        text = (REF / "paper" / f"{name}-exclusive-complete.hoa").read_text()
        assert hoa_mission(text, name, exclusive="all").ldba.num_states == states
