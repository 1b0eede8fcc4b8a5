"""Settings of the product environment that are not part of the map or the mission."""

from __future__ import annotations

from dataclasses import dataclass

from ltlsynth.errors import ConfigError

__all__ = ["EnvConfig"]


@dataclass(frozen=True)
class EnvConfig:
    """Reward constants, episode limit, disturbance and the success rule of ``ProductEnv``.

    The paper (eq. 6) only says r_p > 0 and r_n < 0. We default to r_p = 1 and r_n = -1:
    a penalty as large as the reward makes entering the sink N as bad as one step of progress
    is good — the paper found the negative reward essential around Bottomless Bay, and a
    symmetric pair is the neutral choice that does not favour caution over progress by fiat.
    Values then lie in [-1, 1/(1-γ)]; the learner's ``reward_scale`` rescales what it stores
    (Melas at γ = 0.998: returns up to 500 destabilised the critics, docs/results.md).
    """

    r_pos: float = 1.0
    """r_p of eq. 6: given when the new automaton state is in the accepting frontier."""
    r_neg: float = -1.0
    """r_n of eq. 6: given when the new automaton state is in the sink set N."""
    max_steps: int | None = None
    """Episode limit (truncation); None takes the map's ``max_steps``."""
    disturbance: float = 0.0
    """Bound on an extra displacement per step, as a fraction of D: uniform in a disc of radius
    ``disturbance * D`` (the paper's "highest possible disturbance"); 0 turns it off."""
    success_cycles: int = 3
    """K: full accepting cycles a trial needs to count as a success. A cycle is complete when the
    path's own moves have visited every accepting set F_j since the previous cycle (the start's
    label never counts), so K = 3 asks a patrol to make three full rounds; on a reach-then-stay
    mission (one set, an accepting self-loop) it is three steps in the accepting state."""
    success_dwell: int = 20
    """Steps a rover must stay out of the sink N after its K-th accepting cycle before ``success``
    is raised (docs/environment.md). On F G missions (Melas: G(t2 -> G t2)) a first accepting
    visit, or an ε-jump, says nothing yet about staying; 20 steps of D = 2 km show the policy holds
    the target. 0 = success at the K-th cycle itself (the previous rule)."""

    def __post_init__(self) -> None:
        if not self.r_pos > 0:
            raise ConfigError(f"r_pos must be positive (eq. 6), got {self.r_pos}")
        if not self.r_neg < 0:
            raise ConfigError(f"r_neg must be negative (eq. 6), got {self.r_neg}")
        if self.max_steps is not None and self.max_steps < 1:
            raise ConfigError(f"max_steps must be a positive integer, got {self.max_steps}")
        if not self.disturbance >= 0:
            raise ConfigError(f"disturbance must be ≥ 0, got {self.disturbance}")
        if self.success_dwell < 0:
            raise ConfigError(f"success_dwell must be ≥ 0, got {self.success_dwell}")
        if self.success_cycles < 1:
            raise ConfigError(f"success_cycles must be ≥ 1, got {self.success_cycles}")
