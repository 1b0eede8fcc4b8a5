"""A mission ready to train: the spec file read (a formula or an HOA automaton), the map loaded
and checked against the spec's propositions, and the spec made into an LDBA over the map's
letters: its labels that share no pixel with another are mutually exclusive."""

from __future__ import annotations

import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from ltlsynth.automata.hoa_mission import HoaMission, hoa_mission, hoa_propositions
from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.automata.translate import MAX_STATES, Translation
from ltlsynth.cli.specs import is_hoa, read_source
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.horizon import with_planned_limit
from ltlsynth.env.maps import LabelledMap, load_map
from ltlsynth.logic.parser import parse

__all__ = ["Mission", "compile_text", "load_mission", "planned_env_config"]


@dataclass(frozen=True)
class Mission:
    """The spec's text (as run folders keep it), its LDBA and the map."""

    spec_text: str
    ldba: LDBA
    lmap: LabelledMap


def compile_text(
    text: str,
    where: str,
    *,
    hoa: bool,
    exclusive: str | Iterable[str] = (),
    max_states: int | None = None,
    simplify: bool = True,
) -> Translation | HoaMission:
    """The LDBA of a mission's text: an HOA automaton checked and completed, or a formula
    translated; SpecError, AutomatonError or TooManyStatesError naming ``where``.
    ``max_states`` None is the default bound (``translate.state_bound``; ``MAX_STATES`` for
    an automaton)."""
    from ltlsynth.automata.translate import translate  # looked up per call (tests replace it)

    if hoa:
        bound = MAX_STATES if max_states is None else max_states
        return hoa_mission(text, where, exclusive=exclusive, max_states=bound)
    formula = parse(text, where)
    return translate(formula, exclusive=exclusive, max_states=max_states, simplify=simplify)


def load_mission(spec: str | Path, map_path: str | Path, max_states: int) -> Mission:
    """Read and translate ``spec`` for the map at ``map_path``; SpecError, AutomatonError,
    MapError (a proposition the map lacks) or TooManyStatesError naming the file or the limit."""
    text, where = read_source(spec)
    hoa = is_hoa(spec, text)
    lmap = load_map(map_path)
    exclusive = exclusive_on_map(text, where, hoa, lmap)
    ldba = compile_text(text, where, hoa=hoa, exclusive=exclusive, max_states=max_states).ldba
    return Mission(text, ldba, lmap)


def exclusive_on_map(text: str, where: str, hoa: bool, lmap: LabelledMap) -> tuple[str, ...]:
    """The spec's propositions that the map makes mutually exclusive (those sharing no pixel
    with another); MapError for one the legend does not bind, a warning per unused label."""
    atoms = set(hoa_propositions(text, where) if hoa else parse(text, where).atoms)
    lmap.check_propositions(sorted(atoms))
    return tuple(name for name in lmap.exclusive if name in atoms)


def planned_env_config(mission: Mission, config: EnvConfig, legend: str | Path) -> EnvConfig:
    """``config`` with the episode limit planned for the mission where neither it nor the
    legend sets one (``ltlsynth.env.horizon``), said in one line on stderr."""
    config, planned = with_planned_limit(mission.ldba, mission.lmap, config)
    if planned is not None:
        print(f"ltlsynth: {planned.describe(str(legend))}", file=sys.stderr)
    return config
