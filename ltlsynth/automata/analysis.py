"""Graph analyses of automata: exact lasso acceptance, SCCs, limit-determinism, sink components.

``accepts`` is the test oracle of the whole project, so it decides acceptance of an
ultimately periodic word u·v^ω *exactly*: it builds the product of the automaton with the
|u|+|v| positions of the lasso (ε-edges stay at the same position), and the word is
accepted iff some strongly connected component of that product graph is reachable from
(q_0, 0), contains at least one letter-reading edge (so the run reads infinitely many
letters; cycles of the product only exist on loop positions) and meets every accepting
set F_j. No finite prefix is ever simulated. SCCs and condensations come from networkx.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import networkx as nx

from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.errors import AutomatonError
from ltlsynth.logic.semantics import Lasso

__all__ = [
    "LimitDeterminism",
    "accepting_sccs",
    "accepts",
    "graph",
    "is_limit_deterministic",
    "lasso_letters",
    "productive",
    "reachable",
    "sink_components",
]


def graph(aut: Automaton) -> nx.DiGraph:
    """The state graph of ``aut``: labelled and ε-edges alike (edge attribute ``eps``)."""
    g = nx.DiGraph()
    g.add_nodes_from(range(aut.num_states))
    for e in aut.edges:
        g.add_edge(e.src, e.dst, eps=False)
    for s, d in aut.epsilon:
        if not g.has_edge(s, d):
            g.add_edge(s, d, eps=True)
    return g


def reachable(aut: Automaton, sources: Iterable[int] | None = None) -> frozenset[int]:
    """States reachable (by labelled or ε-edges) from ``sources`` (default: the initial states)."""
    todo = list(aut.initial if sources is None else sources)
    seen = set(todo)
    eps: dict[int, list[int]] = {}
    for s, d in aut.epsilon:
        eps.setdefault(s, []).append(d)
    while todo:
        q = todo.pop()
        for nxt in [e.dst for e in aut.out(q)] + eps.get(q, []):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return frozenset(seen)


def _has_internal_letter_edge(aut: Automaton, scc: frozenset[int]) -> bool:
    return any(e.dst in scc for q in scc for e in aut.out(q))


def accepting_sccs(aut: Automaton) -> list[frozenset[int]]:
    """SCCs that carry an accepting cycle: a letter-reading edge inside and a state of every F_j."""
    result = []
    for comp in nx.strongly_connected_components(graph(aut)):
        scc = frozenset(comp)
        if _has_internal_letter_edge(aut, scc) and all(scc & f for f in aut.acceptance):
            result.append(scc)
    return sorted(result, key=min)


def productive(aut: Automaton) -> frozenset[int]:
    """States from which some accepting cycle can be reached (all others are useless)."""
    g = graph(aut)
    targets = set().union(*accepting_sccs(aut)) if aut.num_states else set()
    rev = g.reverse(copy=False)
    seen = set(targets)
    todo = list(targets)
    while todo:
        q = todo.pop()
        for p in rev.successors(q):
            if p not in seen:
                seen.add(p)
                todo.append(p)
    return frozenset(seen)


def lasso_letters(aut: Automaton, word: Lasso) -> list[int]:
    """Alphabet indices of the |u|+|v| letters of ``word`` (other propositions are ignored)."""
    alphabet = aut.alphabet
    position = {a: i for i, a in enumerate(alphabet.aps)}
    result = []
    for i in range(word.positions):
        letter = word.letter(i)
        mask = 0
        for name in letter:
            if name in position:
                mask |= 1 << position[name]
        k = alphabet.index_of_mask(mask)
        if k is None:
            raise AutomatonError(
                f"letter {sorted(letter)} at position {i} breaks the exclusivity of "
                f"{sorted(alphabet.exclusive)}"
            )
        result.append(k)
    return result


def accepts(aut: Automaton, word: Lasso) -> bool:
    """Exactly: does the generalized Büchi automaton ``aut`` (with ε-edges) accept u·v^ω?"""
    letters = lasso_letters(aut, word)
    n = word.positions
    succ = [word.successor(i) for i in range(n)]
    eps: dict[int, list[int]] = {}
    for s, d in aut.epsilon:
        eps.setdefault(s, []).append(d)
    g = nx.DiGraph()
    start = [(q, 0) for q in sorted(aut.initial)]
    g.add_nodes_from(start)
    todo = list(start)
    while todo:
        node = todo.pop()
        q, i = node
        nexts = [((d, succ[i]), False) for d in aut.successors(q, letters[i])]
        nexts += [((d, i), True) for d in eps.get(q, ())]
        for nxt, is_eps in nexts:
            if nxt not in g:
                todo.append(nxt)
            if not g.has_edge(node, nxt) or not is_eps:
                g.add_edge(node, nxt, eps=is_eps)
    for comp in nx.strongly_connected_components(g):
        if not all(any(q in f for q, _ in comp) for f in aut.acceptance):
            continue
        if any(not data["eps"] and v in comp for u in comp for v, data in g.adj[u].items()):
            return True
    return False


@dataclass(frozen=True)
class LimitDeterminism:
    """Result of ``is_limit_deterministic``: Def. 4's partition Q_N / Q_D, or why there is none.

    ``q_d`` is the largest set of states that is closed under successors (labelled and ε),
    has no ε-edges and at most one successor per letter; the automaton is limit-deterministic
    iff every accepting set lies inside it. A missing move is allowed (read it as a move into
    an implicit rejecting sink); ``complete`` says whether Q_D has no missing move.
    """

    ok: bool
    q_n: frozenset[int]
    q_d: frozenset[int]
    complete: bool
    reason: str = ""

    def __bool__(self) -> bool:
        return self.ok


def _first_conflict(aut: Automaton, q: int) -> int | None:
    """A letter on which q has two labelled successors, or None."""
    seen = 0
    for e in aut.out(q):
        clash = seen & e.guard
        if clash:
            return (clash & -clash).bit_length() - 1
        seen |= e.guard
    return None


def is_limit_deterministic(aut: Automaton) -> LimitDeterminism:
    """Find the partition Q_N / Q_D of Def. 4, or name the state and letter that prevent it."""
    eps_out = {s for s, _ in aut.epsilon}
    why: dict[int, str] = {}
    for q in range(aut.num_states):
        k = _first_conflict(aut, q)
        if k is not None:
            why[q] = f"state {q} has two moves on letter {sorted(aut.alphabet.letter_aps(k))}"
        elif q in eps_out:
            why[q] = f"state {q} has an ε-edge"
    bad = set(why)
    g = graph(aut)
    rev = g.reverse(copy=False)
    todo = list(bad)
    parent: dict[int, int] = {}
    while todo:
        p = todo.pop()
        for q in rev.successors(p):
            if q not in bad:
                bad.add(q)
                parent[q] = p
                todo.append(q)
    q_d = frozenset(range(aut.num_states)) - bad
    q_n = frozenset(bad)
    full = aut.alphabet.true
    complete = all(_union(e.guard for e in aut.out(q)) == full for q in q_d)
    for j, f in enumerate(aut.acceptance):
        outside = sorted(f & q_n)
        if outside:
            q = outside[0]
            path = [q]
            while path[-1] in parent:
                path.append(parent[path[-1]])
            reason = f"accepting state {q} (in F{j + 1})"
            if len(path) > 1:
                reason += " reaches " + " -> ".join(map(str, path[1:])) + ", and"
            reason += " " + why[path[-1]]
            return LimitDeterminism(False, q_n, q_d, complete, reason)
    return LimitDeterminism(True, q_n, q_d, complete)


def _union(guards: Iterable[int]) -> int:
    g = 0
    for x in guards:
        g |= x
    return g


def sink_components(aut: Automaton) -> frozenset[int]:
    """The set N of Def. 5: union of the SCCs that miss some accepting set and cannot be left.

    "Cannot be escaped" is read on the condensation: a component is a sink when no edge
    (labelled or ε) leaves it — a bottom SCC — and it does not meet every F_j (or it
    carries no cycle at all, e.g. a dead end). On trimmed automata (``reduce.trim``), these
    are exactly the states from which no accepting cycle is reachable, i.e. the sink.
    """
    g = graph(aut)
    cond = nx.condensation(g)
    result: set[int] = set()
    for c in cond.nodes:
        if cond.out_degree(c):
            continue
        members = frozenset(cond.nodes[c]["members"])
        accepting = _has_internal_letter_edge(aut, members) and all(
            members & f for f in aut.acceptance
        )
        if not accepting:
            result |= members
    return frozenset(result)
