"""learn layer of ltlsynth (see docs/design.md: imports point down only)."""
