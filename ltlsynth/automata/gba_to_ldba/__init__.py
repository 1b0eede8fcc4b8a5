"""GBA → complete LDBA (paper, Def. 4), the automaton the learner trains on.

``to_ldba`` is the entry point: it builds raw LDBAs by semi-determinisation
(``semideterminize``, subset and breakpoint constructions, with ``subsets``) or through the
deterministic automata of ``dba``, and keeps the smallest. ``gf_fg`` is a direct
construction for Boolean combinations of ``G F p`` and ``F G p``. Every raw LDBA is a
``partial.PartialLDBA`` and goes through the same ``pipeline`` of named passes
(``passes/``: trim, bisimulation, merge_equivalent, redirect_jumps, join_jumps,
drop_copies, split_unions, complete).
"""
