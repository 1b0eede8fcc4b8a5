"""Guards printed for people (re-parse to the same guard) and as HOA labels (exact over 2^AP)."""

from __future__ import annotations

from unittest import mock

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlsynth.automata.analysis.language import meeting_pairs
from ltlsynth.automata.io.hoa import parse_hoa_label
from ltlsynth.automata.io.hoa_labels import excluded_label, hoa_label
from ltlsynth.automata.model import bdd, guards
from ltlsynth.automata.model.alphabet import BDD, Alphabet, bdd_variable
from ltlsynth.automata.model.guards import cubes, format_guard, guard_of_formula, isop
from ltlsynth.errors import AutomatonError
from ltlsynth.logic.formula import Atom, Finally

APS = ("a", "b", "t1", "t2", "u")


@st.composite
def alphabets_and_guards(draw: st.DrawFn) -> tuple[Alphabet, int]:
    """A random alphabet (1–5 propositions, some exclusive) and a random guard over it."""
    n = draw(st.integers(1, len(APS)))
    aps = APS[:n]
    exclusive = draw(st.sets(st.sampled_from(aps)))
    alphabet = Alphabet(aps, frozenset(exclusive))
    return alphabet, alphabet.from_table(draw(st.integers(0, (1 << alphabet.size) - 1)))


MELAS = Alphabet(("t1", "t2", "u"), frozenset({"t1", "t2", "u"}))


@pytest.mark.parametrize(
    ("table", "spot", "unicode"),
    [
        (0b0001, "!t1 & !t2 & !u", "¬t1 ∧ ¬t2 ∧ ¬u"),
        (0b0010, "t1", "t1"),
        (0b0110, "t1 | t2", "t1 ∨ t2"),
        (0b0101, "!t1 & !u", "¬t1 ∧ ¬u"),
        (0b1111, "1", "⊤"),
        (0, "0", "⊥"),
    ],
)
def test_exclusive_group_prints_as_one_variable(table: int, spot: str, unicode: str) -> None:
    guard = MELAS.from_table(table)
    assert format_guard(guard, MELAS) == spot
    assert format_guard(guard, MELAS, "unicode") == unicode


def test_free_and_exclusive_propositions_mix() -> None:
    a = Alphabet(("a", "t1", "t2", "t3"), frozenset({"t1", "t2", "t3"}))
    g = a.ap("a") & (a.ap("t1") | a.ap("t2"))
    assert format_guard(g, a) == "a & (t1 | t2)"
    assert format_guard(a.ap("a") | a.ap("t3"), a) == "a | t3"


def test_plain_alphabet_sum_of_products() -> None:
    a = Alphabet.of(["a", "b", "c"])
    g = (a.ap("a") & a.negate(a.ap("b"))) | a.ap("c")
    assert format_guard(g, a) == "a & !b | c"
    assert hoa_label(g, a) == "0&!1 | 2"


def test_quoted_proposition_names() -> None:
    a = Alphabet.of(["Go", "x y"])
    assert format_guard(a.ap("Go") & a.negate(a.ap("x y")), a) == '"Go" & !"x y"'


def test_unknown_style_is_an_error() -> None:
    with pytest.raises(AutomatonError, match="unknown guard style"):
        format_guard(MELAS.true, MELAS, "latex")


@settings(max_examples=150, deadline=None)
@given(alphabets_and_guards())
def test_printed_guard_reparses_to_the_same_guard(case: tuple[Alphabet, int]) -> None:
    from ltlsynth.logic import parser

    alphabet, guard = case
    text = format_guard(guard, alphabet)
    assert guard_of_formula(parser.parse(text), alphabet) == guard, text


@settings(max_examples=150, deadline=None)
@given(alphabets_and_guards(), st.booleans())
def test_hoa_label_round_trip(case: tuple[Alphabet, int], sink: bool) -> None:
    alphabet, guard = case
    assert parse_hoa_label(hoa_label(guard, alphabet, with_excluded=sink), alphabet) == guard


def _two_or_more(alphabet: Alphabet, mask: int) -> bool:
    bits = [i for i, a in enumerate(alphabet.aps) if a in alphabet.exclusive and mask >> i & 1]
    return len(bits) >= 2


@settings(max_examples=150, deadline=None)
@given(alphabets_and_guards(), st.booleans())
def test_hoa_label_is_exact_over_all_of_2_to_the_ap(case: tuple[Alphabet, int], sink: bool) -> None:
    alphabet, guard = case
    full = Alphabet(alphabet.aps)  # every letter of 2^AP; letter k is the AP mask k
    label = hoa_label(guard, alphabet, with_excluded=sink)
    got = parse_hoa_label(label, full)
    position = {a: i for i, a in enumerate(alphabet.aps)}
    masks = [sum(1 << position[a] for a in alphabet.letter_aps(k)) for k in range(alphabet.size)]
    expected = {masks[k] for k in alphabet.letters_in(guard)}
    if sink and len(alphabet.exclusive) >= 2:
        expected |= {m for m in range(1 << len(alphabet.aps)) if _two_or_more(alphabet, m)}
    assert set(full.letters_in(got)) == expected, label


def _eval_sop(label: str, mask: int) -> bool:
    """Evaluate a sum-of-products HOA label (our output form) on one AP mask."""
    if label in ("t", "f"):
        return label == "t"
    for cube in label.split(" | "):
        ok = True
        for lit in cube.split("&"):
            neg = lit.startswith("!")
            ok &= bool(mask >> int(lit.lstrip("!")) & 1) != neg
        if ok:
            return True
    return False


def test_exact_labels_for_40_exclusive_targets() -> None:
    names = [f"t{i}" for i in range(1, 41)]
    a = Alphabet((*names, "u", "x"), frozenset([*names, "u"]))
    assert a.size == 84
    guard = a.negate(a.ap("t1") | a.ap("u")) & a.ap("x")
    label = hoa_label(guard, a)
    assert parse_hoa_label(label, a) == guard
    x = 1 << 41
    assert _eval_sop(label, x) and _eval_sop(label, x | 1 << 5)
    assert not _eval_sop(label, x | 1 << 5 | 1 << 6)  # two targets at once: excluded
    assert not _eval_sop(label, x | 1)  # t1
    sink = hoa_label(guard, a, with_excluded=True)
    assert _eval_sop(sink, 1 << 5 | 1 << 6) and not _eval_sop(sink, 1 << 5)
    assert hoa_label(a.true, a, with_excluded=True) == "t"


def test_excluded_label() -> None:
    assert excluded_label(MELAS) == "0&1 | 0&2 | 1&2"


def test_spot_labels_for_melas_match_autfilt() -> None:
    # The labels of ../shared/ref/paper/melas-exclusive-complete.hoa, state 2.
    assert hoa_label(MELAS.from_table(0b0100), MELAS) == "!0&1&!2"
    assert hoa_label(MELAS.from_table(0b0011), MELAS) == "!1&!2"
    assert hoa_label(MELAS.from_table(0b1000), MELAS, with_excluded=True) == "0&1 | 2"


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 4), st.integers(1, 3), st.data())
def test_isop_is_an_irredundant_cover(nfree: int, nchoice: int, data: st.DataObject) -> None:
    free = [f"f{j}" for j in range(nfree)]
    excl = [f"e{c}" for c in range(1, nchoice)]
    alphabet = Alphabet((*free, *excl), frozenset(excl))
    size = alphabet.size
    upper = data.draw(st.integers(0, (1 << size) - 1))
    lower = upper & data.draw(st.integers(0, (1 << size) - 1))
    space = alphabet.space
    dont_care = BDD.neg(space.care)
    lo, up = alphabet.from_table(lower).node, alphabet.from_table(upper).node
    cubes = isop(lo, BDD.disj(up, dont_care), space.free, space.choices)

    def cover(cs: list) -> int:
        out = 0
        for k in range(size):
            bits, choice = k & ((1 << nfree) - 1), k >> nfree
            for c in cs:
                if bits & c.pos == c.pos and not bits & c.neg and c.choices >> choice & 1:
                    out |= 1 << k
                    break
        return out

    f = cover(cubes)
    assert lower & ~f == 0 and f & ~upper == 0
    for i in range(len(cubes)):
        assert lower & ~cover(cubes[:i] + cubes[i + 1 :]), "a cube is redundant"


@settings(max_examples=150, deadline=None)
@given(alphabets_and_guards(), st.integers(0))
def test_meets_and_implies_agree_with_the_built_guards(case: tuple, table: int) -> None:
    alphabet, g = case
    h = alphabet.from_table(table % (1 << alphabet.size))  # a second guard, same alphabet
    assert g.meets(h) == bool(g & h)
    assert g.implies(h) == (not g - h)
    assert g.implies(g | h) and (not g or g.meets(g))


def _table(alphabet: Alphabet, g) -> int:
    return sum(1 << k for k in alphabet.letters_in(g))


for _name in ("w3", "w1", "w2"):  # BDD variables numbered against the alphabet's order
    bdd_variable(_name)
SHUFFLED = (Alphabet(("w1", "w2", "w3")), Alphabet(("w1", "w2", "w3"), frozenset({"w2"})))


@settings(max_examples=150, deadline=None)
@given(
    alphabets_and_guards() | st.sampled_from(SHUFFLED).map(lambda a: (a, a.from_table(0))),
    st.integers(0),
    st.integers(0),
)
def test_lowest_letter_and_order_agree_with_the_truth_tables(case, one: int, two: int) -> None:
    alphabet = case[0]
    g = case[1] | alphabet.from_table(one % (1 << alphabet.size))
    h = alphabet.from_table(two % (1 << alphabet.size))
    if g:
        assert g.lowest() == min(alphabet.letters_in(g))
    assert (g < h) == (_table(alphabet, g) < _table(alphabet, h))
    assert (h < g) == (_table(alphabet, h) < _table(alphabet, g))


def test_meeting_pairs_of_disjoint_guard_lists() -> None:
    a = Alphabet.of(["p", "q", "r"])
    p, q, r = a.ap("p"), a.ap("q"), a.ap("r")
    xs = (p & q, p - q, ~p)
    ys = (~p & r, p - q, p & q | ~p - r)
    expected = tuple((i, j) for i, x in enumerate(xs) for j, y in enumerate(ys) if x & y)
    assert meeting_pairs(xs, ys) == expected == ((0, 2), (1, 1), (2, 0), (2, 2))


@settings(max_examples=150, deadline=None)
@given(
    st.integers(1, len(APS)),
    st.lists(st.integers(0), max_size=12),
    st.lists(st.integers(0), max_size=12),
    st.sampled_from([0, 1, 4, bdd._FEW_PAIRS]),
)
def test_meeting_finds_exactly_the_pairs_that_share_a_letter(
    n: int, left: list[int], right: list[int], few: int
) -> None:
    """Any two lists of guards, overlapping or not, true and false ones among them, and split
    down to single pairs or tested pair by pair (``few``)."""
    alphabet = Alphabet(APS[:n])
    xs = [alphabet.from_table(t % (1 << alphabet.size)).node for t in left]
    ys = [alphabet.from_table(t % (1 << alphabet.size)).node for t in right]
    expected = {(i, j) for i, x in enumerate(xs) for j, y in enumerate(ys) if BDD.conj(x, y)}
    with mock.patch.object(bdd, "_FEW_PAIRS", few):
        assert BDD.meeting(xs, ys) == expected


@settings(max_examples=150, deadline=None)
@given(
    st.integers(1, len(APS)),
    st.integers(0),
    st.lists(st.integers(0), max_size=8),
)
def test_partition_splits_the_letters_by_which_guards_hold(
    n: int, start: int, tables: list[int]
) -> None:
    """Each part is the letters of ``start`` that satisfy exactly the guards of its bitset;
    the parts are not empty and cover ``start``."""
    alphabet = Alphabet(APS[:n])
    tables_of = 1 << alphabet.size  # the truth tables over its letters
    s = alphabet.from_table(start % tables_of).node
    nodes = [alphabet.from_table(t % tables_of).node for t in tables]
    parts = BDD.partition(s, nodes)
    covered = BDD.disj_all(parts.values())
    assert covered == s and all(parts.values())
    for mask, part in parts.items():
        want = s
        for i, u in enumerate(nodes):
            want = BDD.conj(want, u) if mask >> i & 1 else BDD.diff(want, u)
        assert part == want


@settings(max_examples=150, deadline=None)
@given(st.integers(1, len(APS)), st.lists(st.integers(0), max_size=10))
def test_claims_are_the_letters_no_earlier_guard_holds_on(n: int, tables: list[int]) -> None:
    """Each claim is its guard less the union of the guards before it (true, false and
    repeated guards among them)."""
    alphabet = Alphabet(APS[:n])
    nodes = [alphabet.from_table(t % (1 << alphabet.size)).node for t in tables]
    expected = [BDD.diff(u, BDD.disj_all(nodes[:k])) for k, u in enumerate(nodes)]
    assert BDD.claims(nodes) == expected


def test_thirty_propositions_are_cheap() -> None:
    a = Alphabet.of(f"p{i}" for i in range(30))
    g = a.ap("p0") & a.negate(a.ap("p29")) | a.ap("p7")
    assert a.size == 1 << 30
    assert format_guard(g, a) == "p0 & !p29 | p7"
    assert a.count(g) == 5 << 27  # 1/2 + 1/8 of the letters
    assert a.lowest(g) == 1 and a.holds(g, a.index(["p7"]))
    assert parse_hoa_label(hoa_label(g, a), a) == g


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("0 &", "<label>:1:4: expected a label expression, got end of input"),
        ("(0 | 1", "<label>:1:7: expected ')' in label, got end of input"),
        ("7", "<label>:1:1: proposition 7 out of range (AP declares 3)"),
        ("@x", "<label>:1:1: undefined alias @x"),
        ("0 1", "<label>:1:3: unexpected '1' after the label"),
        ("0 % 1", "<label>:1:3: unexpected character '%'"),
    ],
)
def test_malformed_labels(text: str, message: str) -> None:
    with pytest.raises(AutomatonError) as err:
        parse_hoa_label(text, MELAS)
    assert str(err.value) == message


def test_guard_of_formula_rejects_temporal_operators() -> None:
    with pytest.raises(AutomatonError, match="not a propositional formula"):
        guard_of_formula(Finally(Atom("t1")), MELAS)
    with pytest.raises(AutomatonError, match="not in the alphabet"):
        guard_of_formula(Atom("zz"), MELAS)


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 6), st.integers(0, 3), st.data())
def test_a_cube_is_printed_as_itself(nfree: int, nexcl: int, data: st.DataObject) -> None:
    """The one-path reading of a cube over free propositions, and of its negation, gives
    what the splitting gives."""
    free = [f"f{j}" for j in range(nfree)]
    excl = [f"e{c}" for c in range(nexcl)]
    alphabet = Alphabet((*free, *excl), frozenset(excl))
    signs = data.draw(
        st.lists(st.sampled_from([None, True, False]), min_size=nfree, max_size=nfree)
    )
    guard = alphabet.true
    for name, sign in zip(free, signs, strict=True):
        if sign is not None:
            atom = guard_of_formula(Atom(name), alphabet)
            guard = guard & (atom if sign else ~atom)
    (cube,) = cubes(guard, alphabet)
    assert cube.pos == sum(1 << j for j, s in enumerate(signs) if s is True)
    assert cube.neg == sum(1 << j for j, s in enumerate(signs) if s is False)
    assert cube.choices == (1 << (nexcl + 1)) - 1
    negated = cubes(~guard, alphabet)  # one cube per literal, negated
    assert len(negated) == sum(s is not None for s in signs) and all(
        (c.pos | c.neg).bit_count() == 1 for c in negated
    )
    with mock.patch.object(guards, "_free_cube", return_value=None):  # split them instead
        assert cubes(guard, alphabet) == [cube]
        assert cubes(~guard, alphabet) == negated


@settings(max_examples=100, deadline=None)
@given(alphabets_and_guards(), st.lists(st.integers(0), max_size=6))
def test_union_and_intersection_of_many_are_the_pairwise_ones(case: tuple, tables: list) -> None:
    alphabet, g = case
    gs = [g, *(alphabet.from_table(t % (1 << alphabet.size)) for t in tables)]
    union, meet = alphabet.false, alphabet.true
    for h in gs:
        union, meet = union | h, meet & h
    assert alphabet.union(gs) == union and alphabet.intersection(gs) == meet
    assert alphabet.union([]) == alphabet.false and alphabet.intersection([]) == alphabet.true
