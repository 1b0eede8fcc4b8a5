"""automata layer of ltlsynth (see DESIGN.md: imports point down only)."""
