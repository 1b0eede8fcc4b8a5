"""What the learner needs from its environment: a small explicit interface, not ``Any``.

``ProductEnv`` (``ltlsynth.env.product``) is the one implementation; a test or a benchmark may
pass anything with these members. The learner reads the shapes, the map's geometry (for its
automatic settings and the planner), the product tables (the planner), the reward range (target
clipping) and the rovers' positions and product states (the planner's headings); it may only
step and reset rovers and move where the explorers restart.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from ltlsynth.env.maps import LabelledMap
from ltlsynth.env.product import ProductTables, Step

__all__ = ["TrainingEnv"]


class TrainingEnv(Protocol):
    """A batched product of rovers and the LDBA, as Algorithm 1 drives it."""

    num_envs: int
    """Rovers stepped at once."""
    obs_dim: int
    """Length of one rover's observation (position, then the frontier bits)."""
    action_dim: int
    """Length of one action, a (sin, cos) heading."""
    max_steps: int
    """Episode limit: the automatic γ is set from it."""
    map: LabelledMap
    """The labelled map: its extent and step length D set the automatic settings."""
    tables: ProductTables
    """The LDBA × frontier product the map's planner searches."""

    @property
    def reward_range(self) -> tuple[float, float]:
        """(r_n, r_p) of eq. 6: every reward lies in this range."""
        ...

    @property
    def positions(self) -> np.ndarray:
        """Rover positions [N, 2] in metres."""
        ...

    @property
    def product_state(self) -> np.ndarray:
        """Product states z = (q, frontier) [N]."""
        ...

    @property
    def exploring_states(self) -> np.ndarray:
        """Live automaton states an explorer can restart in."""
        ...

    def reset(self, seed: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Every rover to a start; (observations, automaton states)."""
        ...

    def reset_done(
        self, done: np.ndarray, start_states: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Restart the rovers in ``done`` (explorers in their own ``start_states``)."""
        ...

    def step(self, action: np.ndarray, epsilon: np.ndarray | None = None) -> Step:
        """Move every rover one product step."""
        ...

    def focus_exploring(self, points: dict[int, np.ndarray], share: float, radius_m: float) -> None:
        """Place a share of each state's exploring starts near ``points`` (per automaton state)."""
        ...

    def state(self) -> dict[str, Any]:
        """The rovers' state, for a checkpoint."""
        ...

    def load_state(self, state: dict[str, Any]) -> None:
        """Restore from ``state()``."""
        ...
