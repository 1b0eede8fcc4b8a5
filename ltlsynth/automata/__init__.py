"""automata layer of ltlsynth (see docs/design.md: imports point down only).

Subpackages in pipeline order: ``model`` (alphabet, guards, automata, LDBA), ``ltl_to_gba``
(tableau, reductions), ``gba_to_ldba`` (constructions and the pass pipeline), ``analysis``
(graphs, lasso acceptance, sinks, language checks), ``io`` (HOA, DOT, summary, atomic files);
``translate`` runs the whole translation.
"""
