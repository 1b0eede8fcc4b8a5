"""Simulation: the quotient of the LDBA by direct simulation, and its little brothers pruned.

Pass contract: the result has the same language, Q_D stays deterministic and closed, every
ε-jump still leads from Q_N into Q_D, and no move goes missing where one was (letters are
only dropped where another move covers them); it is the input itself when nothing changes.

The simulation is direct simulation (``analysis.simulation``) on the *saturated* automaton:
a Q_N state also gets the moves of the Q_D states it jumps to (a run that jumps to d and
reads a from there reads a from the jumping state into δ(d, a); the jump target's own marks
are seen once, so moot). The saturated automaton has every state's language, and closing the
ε-jumps commutes with merging, so:

* **Quotient.** Mutually simulating states merge. In Q_D simulation equivalence is
  bisimilarity (already merged by ``bisimulation``); what is new are Q_N states that merge
  with each other (one Q_N state with the union of their moves and jumps) or with a Q_D state
  (the Q_D state stands for all: moves into the Q_N state go to it; the Q_N state's own moves
  are simulated by the Q_D state's, so dropping them is a pruning of dominated moves).
* **Little brothers** (Bustan & Grumberg; Clemente & Mayr, *Efficient reduction of
  nondeterministic automata*, LMCS 2019: pruning every move (s, a, x) for which s has a move
  (s, a, y) with x strictly simulated by y keeps the language, so any subset of them may go).
  Only Q_N states are non-deterministic: a Q_N state's labelled move loses the letters on
  which another of its moves, labelled or through a jump, reaches a strictly simulating state;
  a jump goes when each of its moves is so dominated or also made by a move that stays.

Seminator and Spot reduce their automata with the same simulations (transition-based there).
"""

from __future__ import annotations

from ltlsynth.automata.analysis.simulation import (
    direct_simulation,
    mutual_classes,
    strictly_above,
)
from ltlsynth.automata.gba_to_ldba.partial import PartialLDBA
from ltlsynth.automata.model.alphabet import Guard
from ltlsynth.automata.model.automaton import Automaton

__all__ = ["SIMULATION_LIMIT", "saturated", "simulation_reduce"]

SIMULATION_LIMIT = 600
"""Above this many states nothing is tried (the simulation is quadratic in the states)."""


def saturated(aut: Automaton, q_n: frozenset[int]) -> Automaton:
    """The ε-free automaton in which each Q_N state also makes its jump targets' moves; every
    state keeps its language."""
    edges = [(e.src, e.dst, e.guard) for e in aut.edges]
    for s, d in aut.epsilon:
        if s in q_n:
            edges.extend((s, e.dst, e.guard) for e in aut.out(d))
    return Automaton.build(aut.alphabet, aut.num_states, aut.initial, edges, aut.acceptance)


def simulation_reduce(part: PartialLDBA) -> PartialLDBA:
    """``part`` quotiented by mutual direct simulation, with the Q_N moves to strictly
    simulated states pruned (see the module docstring); ``part`` itself if nothing changes."""
    aut, q_n = part.automaton, part.q_n
    n = aut.num_states
    if not q_n or n > SIMULATION_LIMIT:
        return part  # a deterministic automaton: simulation equivalence is bisimilarity
    sim = direct_simulation(saturated(aut, q_n))
    cls, reps = mutual_classes(sim)
    for q in range(n):  # a class with a Q_D member is represented by one
        if q not in q_n and reps[cls[q]] in q_n:
            reps[cls[q]] = q
    m = len(reps)
    above = strictly_above(sim, reps)
    moves: list[dict[int, Guard]] = [{} for _ in range(m)]
    jumps: list[set[int]] = [set() for _ in range(m)]
    for q in range(n):
        c = cls[q]
        if reps[c] in q_n or q == reps[c]:  # a Q_D class moves as its Q_D representative
            for e in aut.out(q):
                moves[c][cls[e.dst]] = moves[c].get(cls[e.dst], aut.alphabet.false) | e.guard
    for s, d in aut.epsilon:
        if reps[cls[s]] in q_n:
            jumps[cls[s]].add(cls[d])
    new_q_n = frozenset(c for c in range(m) if reps[c] in q_n)
    changed = m < n
    for c in sorted(new_q_n):
        changed |= _prune(moves, jumps, c, above, aut.alphabet.false)
    if not changed:
        return part
    edges = [(c, d, g) for c in range(m) for d, g in moves[c].items()]
    epsilon = [(c, d) for c in range(m) for d in jumps[c]]
    acceptance = [{cls[q] for q in f if q == reps[cls[q]]} for f in aut.acceptance]
    initial = {cls[q] for q in aut.initial}
    quotient = Automaton.build(aut.alphabet, m, initial, edges, acceptance, epsilon)
    names = [part.names[q] for q in reps]
    for q in aut.initial:  # the initial state's class is named after the whole task
        names[cls[q]] = part.names[q]
    return PartialLDBA(quotient, new_q_n, tuple(names))


def _prune(
    moves: list[dict[int, Guard]], jumps: list[set[int]], c: int, above: list[int], false: Guard
) -> bool:
    """Drop the little brothers of Q_N class c in place (dominance is judged on the moves
    before any pruning, as the theorem asks); whether anything went."""
    # every move of c on the saturated automaton: (target, guard, source: -1 labelled, or jump)
    made = [(x, g, -1) for x, g in moves[c].items()]
    made += [(x, g, j) for j in sorted(jumps[c]) for x, g in moves[j].items()]

    def dominated(x: int) -> Guard:
        """The letters on which c reaches a state strictly simulating x."""
        g = false
        for y, h, _ in made:
            if above[x] >> y & 1:
                g |= h
        return g

    changed = False
    for x in list(moves[c]):
        kept = moves[c][x] & ~dominated(x)
        if kept != moves[c][x]:
            changed = True
            if kept == false:
                del moves[c][x]
            else:
                moves[c][x] = kept
    for j in sorted(jumps[c]):
        others = jumps[c] - {j}

        def covered(x: int, g: Guard, others: set[int] = others) -> bool:
            same = moves[c].get(x, false)
            for o in others:
                same |= moves[o].get(x, false)
            return g.implies(dominated(x) | same)

        if all(covered(x, g) for x, g in moves[j].items()):
            jumps[c].discard(j)
            changed = True
    return changed
