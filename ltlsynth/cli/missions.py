"""A mission ready to train: the spec file read, the map loaded and checked against the spec's
propositions, and the spec translated to an LDBA over the map's mutually exclusive labels."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.automata.translate import translate
from ltlsynth.cli.specs import read_spec, universal_newlines
from ltlsynth.env.maps import LabelledMap, load_map

__all__ = ["Mission", "load_mission"]


@dataclass(frozen=True)
class Mission:
    """The spec's text (as run folders keep it), its LDBA and the map."""

    spec_text: str
    ldba: LDBA
    lmap: LabelledMap


def load_mission(spec: str | Path, map_path: str | Path, max_states: int) -> Mission:
    """Read and translate ``spec`` for the map at ``map_path``; SpecError, MapError (a
    proposition the map lacks) or TooManyStatesError naming the file or the limit."""
    formula = read_spec(spec)
    lmap = load_map(map_path)
    atoms = set(formula.atoms)
    lmap.check_propositions(sorted(atoms))
    exclusive = tuple(name for name in lmap.propositions if name in atoms)
    ldba = translate(formula, exclusive=exclusive, max_states=max_states).ldba
    text = universal_newlines(Path(spec).read_bytes().decode("utf-8"))
    return Mission(text, ldba, lmap)
