"""What an automaton is: the alphabet 2^AP, guards as letter sets, automata, LDBAs.

``alphabet`` (letters, exclusive propositions), ``guards`` (guards from propositional
formulas and as short Boolean expressions), ``automaton`` (state-based generalized Büchi
automata with ε-jumps, paper Def. 3), ``ldba`` (the validated LDBA of Def. 4 with its sink
set N of Def. 5). Every construction of the package builds and returns these frozen types.
"""
