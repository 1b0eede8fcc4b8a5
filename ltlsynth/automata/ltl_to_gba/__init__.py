"""LTL → generalized Büchi automaton (paper, Def. 3): the on-the-fly ``tableau`` of a formula
in negation normal form, then the language-preserving ``reduce`` (trim, acceptance clean-up,
direct simulation, BFS renumbering)."""
