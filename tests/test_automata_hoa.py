"""HOA export/import: exact round trips, Spot's files, other dialect features, clear errors."""

from __future__ import annotations

from pathlib import Path

import pytest
from automata_handmade import fg_ldba, melas_ldba, plain_automaton, random_lassos
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import formulas, lassos

from ltlsynth.automata.analysis.lasso import accepts
from ltlsynth.automata.io.hoa import from_hoa, looks_like_hoa, to_hoa
from ltlsynth.automata.model.alphabet import Alphabet
from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.errors import AutomatonError
from ltlsynth.logic.formula import And, Atom, Finally, Globally
from ltlsynth.logic.semantics import satisfies

SHARED = Path(__file__).resolve().parents[2] / "shared"
REF = SHARED / "ref"
needs_ref = pytest.mark.skipif(not REF.is_dir(), reason="../shared/ref is not available")


# ---------------------------------------------------------------------------------------
# Round trips


@pytest.mark.parametrize("make", [melas_ldba, fg_ldba, plain_automaton])
def test_round_trip_hand_built(make) -> None:
    a = make()
    text = to_hoa(a, name="test")
    back = from_hoa(text)
    assert type(back) is type(a)
    assert back == a
    assert to_hoa(back, name="test") == text


def test_round_trip_restores_epsilon_partition_and_names() -> None:
    a = fg_ldba()
    back = from_hoa(to_hoa(a))
    assert isinstance(back, LDBA)
    assert back.automaton.epsilon == ((0, 1), (0, 2))
    assert (back.q_n, back.q_d, back.sinks) == (a.q_n, a.q_d, a.sinks)
    assert back.automaton.names == a.automaton.names
    assert back.alphabet.exclusive == frozenset({"t1", "t2"})


def test_header_of_an_ldba_with_epsilon() -> None:
    text = to_hoa(fg_ldba())
    assert "acc-name: generalized-Buchi 2\nAcceptance: 2 Inf(0)&Inf(1)\n" in text
    assert (
        "properties: trans-labels explicit-labels state-acc semi-deterministic complete\n" in text
    )
    assert 'ltlsynth-exclusive: "t1" "t2"\n' in text
    assert "ltlsynth-q_n: 0\nltlsynth-sinks: 3\nltlsynth-epsilon: 0 1 0 2\n" in text
    assert "ltlsynth-own-edges: 2 2 3 1 2\n" in text  # 0: own loop + excluded letters


def test_folding_epsilon_preserves_the_language() -> None:
    """Without our headers (as Spot reads it), the folded automaton accepts the same words."""
    a = fg_ldba()
    text = "\n".join(line for line in to_hoa(a).splitlines() if not line.startswith("ltlsynth-"))
    spot_view = from_hoa(text + "\n")
    assert isinstance(spot_view, Automaton) and not spot_view.epsilon
    for word in random_lassos(["a", "t1", "t2"], 300, seed=1, exclusive=False):
        letters_ok = all(len(x & {"t1", "t2"}) <= 1 for x in (*word.prefix, *word.loop))
        expected = accepts(a.automaton, word) if letters_ok else False
        assert accepts(spot_view, word) == expected, word


def test_melas_matches_autfilt_output_exactly() -> None:
    """Our export of Fig. 3 has the same body as Spot's ``autfilt --exclusive-ap ... -C``."""
    ours = to_hoa(melas_ldba())
    body = ours.split("--BODY--\n")[1]
    if REF.is_dir():
        spot = (REF / "paper" / "melas-exclusive-complete.hoa").read_text()
        assert body == spot.split("--BODY--\n")[1]
    assert "properties: trans-labels explicit-labels state-acc deterministic complete\n" in ours


def test_plain_automaton_properties() -> None:
    text = to_hoa(plain_automaton())
    assert "Start: 0\nStart: 2\n" in text
    props = next(line for line in text.splitlines() if line.startswith("properties:"))
    assert "deterministic" not in props.split() and "complete" not in props.split()


@st.composite
def automata(draw: st.DrawFn) -> Automaton:
    """Random automata: 1–4 propositions (some exclusive), 1–5 states, any edges and ε."""
    aps = ("p", "q", "r", "s")[: draw(st.integers(0, 4))]
    alphabet = Alphabet(aps, frozenset(draw(st.sets(st.sampled_from(aps))) if aps else ()))
    n = draw(st.integers(1, 5))
    state = st.integers(0, n - 1)
    guard = st.integers(1, (1 << alphabet.size) - 1).map(alphabet.from_table)
    edges = draw(st.lists(st.tuples(state, state, guard), max_size=8))
    acceptance = draw(st.lists(st.sets(state), max_size=3))
    epsilon = draw(st.lists(st.tuples(state, state).filter(lambda e: e[0] != e[1]), max_size=3))
    initial = draw(st.sets(state, min_size=1, max_size=2))
    named = draw(st.booleans())
    names = [f's{i} "x"' for i in range(n)] if named else []
    return Automaton.build(alphabet, n, initial, edges, acceptance, epsilon=epsilon, names=names)


@settings(max_examples=120, deadline=None)
@given(automata())
def test_round_trip_random_automata(a: Automaton) -> None:
    assert from_hoa(to_hoa(a)) == a


# ---------------------------------------------------------------------------------------
# Spot's files


def _ref_files() -> list[Path]:
    if not REF.is_dir():
        return []
    return sorted((REF / "hoa").glob("*.hoa")) + sorted((REF / "paper").glob("*.hoa"))


@needs_ref
def test_every_reference_file_parses_and_round_trips() -> None:
    files = _ref_files()
    assert len(files) >= 400
    for path in files:
        text = path.read_text()
        a = from_hoa(text, str(path))
        assert isinstance(a, Automaton)
        states = int(next(x for x in text.splitlines() if x.startswith("States:")).split()[1])
        assert a.num_states == states, path
        assert from_hoa(to_hoa(a), str(path)) == a, path


@needs_ref
def test_spot_melas_agrees_with_fig3_on_exclusive_words() -> None:
    spot = from_hoa((REF / "paper" / "melas-exclusive-complete.hoa").read_text())
    ours = melas_ldba().automaton
    for word in random_lassos(["t1", "t2", "u"], 300, seed=3, exclusive=True):
        assert accepts(spot, word) == accepts(ours, word), word


# ---------------------------------------------------------------------------------------
# Other dialect features

GFA_GFB_TGBA = """HOA: v1 /* GF a & GF b, transition-based generalized Büchi */
States: 1
Start: 0
AP: 2 "a" "b"
Alias: @a 0
Alias: @b 1
acc-name: generalized-Buchi 2
Acceptance: 2 Inf(0)&Inf(1)
properties: trans-labels explicit-labels trans-acc
spot.highlight.edges: 1 1 /* tool-specific, ignored */
--BODY--
State: 0
[@a&@b] 0 {0 1}
[@a&!@b] 0 {0}
[!@a&@b] 0 {1}
[!@a&!@b] 0
--END--
"""


def test_transition_based_generalized_buchi_is_split() -> None:
    a = from_hoa(GFA_GFB_TGBA)
    assert isinstance(a, Automaton) and len(a.acceptance) == 2
    formula = And(Globally(Finally(Atom("a"))), Globally(Finally(Atom("b"))))
    for word in random_lassos(["a", "b"], 300, seed=5):
        assert accepts(a, word) == satisfies(formula, word), word


IMPLICIT = """HOA: v1
States: 2
Start: 0
Start: 1
AP: 1 "a b"
Acceptance: 1 Inf(0)
--BODY--
State: 0 "first \\"one\\"" {0}
0
1
State: [!0] 1
1
--END--
"""


def test_implicit_labels_state_labels_names_and_two_starts() -> None:
    a = from_hoa(IMPLICIT)
    assert a.initial == frozenset({0, 1})
    assert a.names == ('first "one"', "")
    alph = a.alphabet
    assert alph.aps == ("a b",)
    assert a.successors(0, alph.index([])) == (0,)
    assert a.successors(0, alph.index(["a b"])) == (1,)
    assert a.successors(1, alph.index(["a b"])) == ()


def test_t_and_f_acceptance() -> None:
    base = "HOA: v1\nStates: 1\nStart: 0\nAP: 0\nAcceptance: 0 {}\n--BODY--\n"
    base += "State: 0\n[t] 0\n--END--\n"
    assert from_hoa(base.format("t")).acceptance == ()
    assert from_hoa(base.format("f")).acceptance == (frozenset(),)
    aut = from_hoa(base.format("t"))
    assert aut.edges[0].guard == aut.alphabet.true


# ---------------------------------------------------------------------------------------
# Errors, with source:line:col

HEAD = 'HOA: v1\nStates: 2\nStart: 0\nAP: 1 "a"\nAcceptance: 1 Inf(0)\n--BODY--\n'


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "x.hoa:1:1: expected 'HOA: v1' at the start, got end of file"),
        ("HOA: v2\n", "x.hoa:1:6: unsupported HOA version 'v2' (expected v1)"),
        ("HOA: v1\nStates: two\n", "x.hoa:2:9: expected a number of states, got 'two'"),
        (HEAD + "State: 0\n[0] 1\n", "x.hoa:9:1: missing --END-- at the end of the body"),
        (HEAD + "State: 0\n[0 & ] 1\n--END--\n", "x.hoa:8:6: expected a label expression, got ']'"),
        (
            HEAD + "State: 0\n[0 | 3] 1\n--END--\n",
            "x.hoa:8:6: proposition 3 out of range (AP declares 1)",
        ),
        (HEAD + "State: 0\n[0] 5\n--END--\n", "x.hoa:8:5: target state 5 out of range (States: 2)"),
        (HEAD + "State: 0\n[0 1\n--END--\n", "x.hoa:8:1: label '[' is never closed"),
        (
            HEAD + "State: 0\n[0] 1 {0\n--END--\n",
            "x.hoa:9:1: expected '}' closing the acceptance marks, got '--END--'",
        ),
        (HEAD + "State: 0\nState: 0\n--END--\n", "x.hoa:8:8: state 0 is defined twice"),
        (HEAD + "State: 0 /* open\n--END--\n", "x.hoa:7:10: comment '/*' is never closed"),
        (
            HEAD + "State: 0\n[0] 1&0\n--END--\n",
            "x.hoa:8:6: alternating automata (conjunctive targets) are not supported",
        ),
        (
            HEAD.replace("States: 2", "States: 99999999999") + "--END--\n",
            "x.hoa:6:1: 99,999,999,999 states is more than the 1,000,000 this reader accepts",
        ),
        (HEAD + "--ABORT--\n", "x.hoa:7:1: the automaton was aborted (--ABORT--)"),
        (
            HEAD + "State: 0\n--END--\nHOA: v1\n",
            "x.hoa:9:1: text after --END-- (only one automaton per file is read)",
        ),
        (HEAD + "State: 0 $\n", "x.hoa:7:10: unexpected character '$'"),
        (
            HEAD.replace("Inf(0)", "Fin(0)"),
            "x.hoa:5:15: acceptance condition 'Fin(0)' is not (generalized) Büchi; "
            "convert it first, e.g. with 'autfilt -B'",
        ),
        (
            HEAD.replace("Inf(0)", "Inf(0)|Inf(1)"),
            "x.hoa:5:15: acceptance condition 'Inf(0)|Inf(1)' is not (generalized) Büchi; "
            "convert it first, e.g. with 'autfilt -B'",
        ),
        (
            HEAD.replace("1 Inf(0)", "1 Inf(1)"),
            "x.hoa:5:13: acceptance set 1 used but only 1 declared",
        ),
        (HEAD.replace('AP: 1 "a"', 'AP: 2 "a"'), "x.hoa:4:5: AP: declares 2 propositions, lists 1"),
        (
            HEAD.replace("Start: 0", "Start: 0&1"),
            "x.hoa:3:9: alternating automata (Start: with '&') are not supported",
        ),
        (
            HEAD.replace("Start: 0\n", "") + "State: 0\n--END--\n",
            "x.hoa:5:1: missing 'Start:' header (no initial state)",
        ),
        (
            HEAD.replace("Acceptance: 1 Inf(0)\n", "") + "State: 0\n--END--\n",
            "x.hoa:5:1: missing 'Acceptance:' header",
        ),
        (
            HEAD.replace("States: 2", "States: 2\nstates-x: 3\nTool: 1"),
            "x.hoa:4:1: unsupported header Tool: (not part of HOA v1)",
        ),
        (
            HEAD.replace('AP: 1 "a"', 'AP: 1 "a"\nltlsynth-exclusive: "b"') + "--END--\n",
            "x.hoa:5:1: exclusive propositions not in the alphabet: ['b']",
        ),
        (
            HEAD.replace('AP: 1 "a"', 'AP: 1 "a"\nltlsynth-q_n:') + "State: 0\n[0] 1\n--END--\n",
            "x.hoa:7:1: not a valid automaton: state 0 has no move on the letter {} "
            "(no proposition true)",
        ),
        (
            HEAD + "State: 0 {5}\n[t] 0\n--END--\n",
            "x.hoa:7:11: acceptance mark 5 out of range (Acceptance: declares 1)",
        ),
        (
            HEAD + "State: 0\n[t] 1 {0 3}\n--END--\n",
            "x.hoa:8:10: acceptance mark 3 out of range (Acceptance: declares 1)",
        ),
        (
            HEAD.replace("States: 2", "States: 2\nStates: 3"),
            "x.hoa:3:1: header States: given twice (HOA v1 allows it once)",
        ),
        (
            HEAD.replace('AP: 1 "a"', 'AP: 1 "a"\nAP: 1 "b"'),
            "x.hoa:5:1: header AP: given twice (HOA v1 allows it once)",
        ),
        (
            HEAD.replace("Start: 0", "Start: 0\nAlias: @x 0\nAlias: @x !0"),
            "x.hoa:5:8: alias @x is defined twice",
        ),
        (
            HEAD.replace("1 Inf(0)", "1 )Inf(0(("),
            "x.hoa:5:15: acceptance condition ')Inf(0((' is not (generalized) Büchi; "
            "convert it first, e.g. with 'autfilt -B'",
        ),
        (
            HEAD.replace("Start: 0", "Start: 00"),
            "x.hoa:3:8: number 00 has a leading zero (not HOA v1)",
        ),
    ],
)
def test_malformed_hoa_golden_messages(text: str, message: str) -> None:
    with pytest.raises(AutomatonError) as err:
        from_hoa(text, "x.hoa")
    assert str(err.value) == message


@pytest.mark.parametrize(
    ("accept", "sets"),
    [("Inf(0)&t", 1), ("(Inf(0)&(Inf(1)))", 2), ("((Inf(1)))&Inf(0)", 2), ("t&t", 0)],
)
def test_acceptance_as_a_conjunction_of_inf(accept: str, sets: int) -> None:
    """Parentheses anywhere and ``t`` conjuncts: still (generalized) Büchi."""
    text = HEAD.replace("1 Inf(0)", f"2 {accept}") + "State: 0 {0 1}\n[t] 0\n--END--\n"
    assert len(from_hoa(text, "x.hoa").acceptance) == sets


def test_labels_nested_past_the_recursion_limit_parse() -> None:
    deep = "(" * 5000 + "0" + ")" * 5000
    negated = "!" * 100_001 + "0"  # odd: ¬a
    text = HEAD + f"State: 0\n[{deep}] 0\n[{negated}] 1\nState: 1\n[t] 1\n--END--\n"
    aut = from_hoa(text, "x.hoa")
    a = aut.alphabet.ap("a")
    assert [e.guard for e in aut.out(0)] == [a, ~a]


def test_a_byte_order_mark_is_skipped() -> None:
    text = "\ufeff" + HEAD + "State: 0\n[t] 0\n--END--\n"
    assert looks_like_hoa(text) and from_hoa(text, "x.hoa").num_states == 2


def _strip_ours(text: str) -> str:
    """The HOA text as another tool sees it: without our ``ltlsynth-*`` headers."""
    return "".join(line for line in text.splitlines(True) if not line.startswith("ltlsynth-"))


@settings(max_examples=40, deadline=None)
@given(
    formulas(("a", "b", "c"), max_nodes=10),
    st.sets(st.sampled_from(("a", "b", "c"))),
    st.lists(lassos(("a", "b", "c"), 3, 3), min_size=10, max_size=10),
)
def test_exported_ldba_means_the_formula_over_2_to_the_ap(formula, exclusive, words) -> None:
    """Read as Spot reads it (folded ε, exact labels, excluded letters rejected)."""
    from ltlsynth.automata.translate import translate

    t = translate(formula, exclusive=tuple(sorted(exclusive & formula.atoms)))
    text = to_hoa(t.ldba)
    assert from_hoa(text) == t.ldba
    spot_view = from_hoa(_strip_ours(text))
    excl = t.ldba.alphabet.exclusive
    for word in words:
        allowed = all(len(x & excl) <= 1 for x in (*word.prefix, *word.loop))
        assert accepts(spot_view, word) == (allowed and satisfies(formula, word)), word


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_mutated_hoa_fails_only_with_automaton_error(data: st.DataObject) -> None:
    """Bad input never escapes as another exception (a bug would exit 3, not 1)."""
    text = to_hoa(fg_ldba())
    pieces = [
        "[",
        "]",
        "{",
        "}",
        "(",
        ")",
        "&",
        "|",
        "!",
        '"',
        "/*",
        "*/",
        "@a",
        "t",
        "f",
        "9",
        "State:",
        "--END--",
        "--BODY--",
        "Inf(0)",
        "Fin(1)",
        "\n",
        " ",
        "-",
        "x:",
        "0",
    ]
    for _ in range(data.draw(st.integers(1, 4))):
        i = data.draw(st.integers(0, len(text)))
        j = data.draw(st.integers(i, min(len(text), i + 8)))
        text = text[:i] + data.draw(st.sampled_from(["", *pieces])) + text[j:]
    try:
        from_hoa(text, "m.hoa")
    except AutomatonError as exc:
        assert str(exc).startswith("m.hoa:"), str(exc)
