"""Exact acceptance of ultimately periodic words: the test oracle of the whole project.

``accepts`` decides acceptance of u·v^ω *exactly*: it builds the product of the automaton
with the |u|+|v| positions of the lasso (ε-edges stay at the same position), and the word is
accepted iff some strongly connected component of that product graph is reachable from
(q_0, 0), contains at least one letter-reading edge (so the run reads infinitely many
letters; cycles of the product only exist on loop positions) and meets every accepting
set F_j. No finite prefix is ever simulated. SCCs come from networkx.
"""

from __future__ import annotations

import networkx as nx

from ltlsynth.automata.model.automaton import Automaton
from ltlsynth.errors import AutomatonError
from ltlsynth.logic.semantics import Lasso

__all__ = ["accepts", "lasso_letters"]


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
