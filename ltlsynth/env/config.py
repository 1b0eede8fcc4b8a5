"""Settings of the product environment that are not part of the map or the mission."""

from __future__ import annotations

from dataclasses import dataclass

from ltlsynth.ranges import Range, check_fields

__all__ = ["ENV_RANGES", "EnvConfig"]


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
        check_fields(self, ENV_RANGES)


ENV_RANGES: dict[str, Range] = {
    "r_pos": Range(0.0, 1e6, open_lo=True, words="positive (eq. 6) and at most 1e6"),
    "r_neg": Range(-1e6, 0.0, open_hi=True, words="negative (eq. 6) and at least -1e6"),
    "max_steps": Range(1, 2**31),
    "disturbance": Range(0.0, 100.0),
    "success_cycles": Range(1, 1_000_000),
    "success_dwell": Range(0, 2**31),
}
"""Field name → allowed values of every numeric ``EnvConfig`` setting (r_p > 0 > r_n: eq. 6)."""
