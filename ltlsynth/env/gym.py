"""Gymnasium faces of the product environment: one rover (``RoverEnv``) and N (``RoverVectorEnv``).

Both wrap ``ProductEnv``. Observation: a Dict with ``"state"`` — (x, y) in [-1, 1] plus one
0/1 entry per accepting set when there are several (the frontier) — and ``"q"``, the
automaton state (Discrete). Action: a Box(-1, 1, (2,)) heading (sin θ, cos θ) when the
automaton has no ε-edges; otherwise a Dict with ``"heading"`` and ``"epsilon"``
(Discrete(1 + max ε-count)): 0 moves the rover, k ≥ 1 takes the k-th ε-edge of the current
state (targets ascending); a k the current state does not have moves the rover instead.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ltlsynth.automata.model.ldba import LDBA
from ltlsynth.env.config import EnvConfig
from ltlsynth.env.maps import LabelledMap, read_rgb
from ltlsynth.env.product import ProductEnv

__all__ = ["RoverEnv", "RoverVectorEnv", "action_space_for", "observation_space_for"]


def observation_space_for(env: ProductEnv) -> spaces.Dict:
    """The single-rover observation space of a product environment."""
    return spaces.Dict(
        {
            "state": spaces.Box(-1.0, 1.0, (env.obs_dim,), dtype=np.float32),
            "q": spaces.Discrete(env.num_states),
        }
    )


def action_space_for(env: ProductEnv) -> spaces.Space[Any]:
    """Box heading, or Dict(heading, epsilon) when the automaton has ε-edges."""
    heading = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
    if env.max_epsilon == 0:
        return heading
    return spaces.Dict({"heading": heading, "epsilon": spaces.Discrete(env.max_epsilon + 1)})


def _split(env: ProductEnv, action: Any, n: int) -> tuple[np.ndarray, np.ndarray | None]:
    """(headings [n, 2], ε-choices [n] or None); ε-choices the state lacks become moves."""
    if isinstance(action, dict):
        heading = np.asarray(action["heading"], dtype=np.float64).reshape(n, 2)
        eps = np.asarray(action["epsilon"], dtype=np.int64).reshape(n)
        eps = np.where((eps >= 0) & (eps <= env.epsilon_counts[env.q]), eps, 0)
        return heading, eps
    return np.asarray(action, dtype=np.float64).reshape(n, 2), None


def _seed_from(rng: np.random.Generator) -> int:
    return int(rng.integers(0, 2**63 - 1))


class RoverEnv(gymnasium.Env):
    """One rover on a labelled map, following an LDBA (the product MDP), as a ``gymnasium.Env``."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        ldba: LDBA,
        lmap: LabelledMap,
        config: EnvConfig | None = None,
        render_mode: str | None = None,
    ) -> None:
        self.product = ProductEnv(ldba, lmap, num_envs=1, config=config)
        self.observation_space = observation_space_for(self.product)
        self.action_space = action_space_for(self.product)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be 'rgb_array' or None, got {render_mode!r}")
        self.render_mode = render_mode
        self._path: list[tuple[float, float]] = []
        self._background: np.ndarray | None = None

    def _obs(self, obs: np.ndarray, q: np.ndarray) -> dict[str, Any]:
        return {"state": obs[0], "q": int(q[0])}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Start a new episode; ``options={"start": (x, y)}`` (metres) overrides the map's start."""
        super().reset(seed=seed)
        starts = None
        if options and "start" in options:
            starts = np.asarray(options["start"], dtype=np.float64).reshape(1, 2)
        obs, q = self.product.reset(
            seed=None if seed is None else _seed_from(self.np_random), starts=starts
        )
        self._path = [tuple(self.product.positions[0].tolist())]
        info = {"q": int(q[0]), "resets": int(self.product.resets[0]), "cycles": 0}
        return self._obs(obs, q), info

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        """One product step; info has q, label (a proposition or ""), reset, resets, cycles
        (full accepting cycles this episode), success, frontier."""
        heading, eps = _split(self.product, action, 1)
        st = self.product.step(heading, eps)
        self._path.append(tuple(self.product.positions[0].tolist()))
        label = int(st.info["label"][0])
        info = {
            "q": int(st.q[0]),
            "label": self.product.map.class_name(label),
            "reset": bool(st.info["reset"][0]),
            "resets": int(st.info["resets"][0]),
            "cycles": int(st.info["cycles"][0]),
            "success": bool(st.success[0]),
            "frontier": int(st.info["frontier"][0]),
        }
        return (
            self._obs(st.obs, st.q),
            float(st.reward[0]),
            bool(st.terminated[0]),
            bool(st.truncated[0]),
            info,
        )

    def render(self) -> np.ndarray | None:
        """The map with the episode's path so far (RGB array), in ``rgb_array`` mode."""
        if self.render_mode != "rgb_array":
            return None
        import cv2

        lm = self.product.map
        if self._background is None:
            self._background = read_rgb(lm.image_path)
        img = self._background.copy()
        rows, cols = lm.shape
        pts = np.array(self._path, dtype=np.float64).reshape(-1, 2)
        pix = np.stack([pts[:, 0] * cols / lm.width_m, pts[:, 1] * rows / lm.height_m], 1)
        pix = np.round(pix).astype(np.int32)
        cv2.polylines(img, [pix], False, (255, 255, 255), 1)
        cv2.circle(img, tuple(int(v) for v in pix[-1]), 3, (255, 255, 0), -1)
        return img


class RoverVectorEnv(VectorEnv):
    """N rovers as a ``gymnasium.vector.VectorEnv`` over one native ``ProductEnv``.

    Autoreset is same-step: a finished rover is reset inside ``step``, which returns its new
    first observation, with the last one under ``infos["final_obs"]`` (mask ``"_final_obs"``).
    """

    metadata: ClassVar[dict[str, Any]] = {"autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(
        self,
        ldba: LDBA,
        lmap: LabelledMap,
        num_envs: int,
        config: EnvConfig | None = None,
    ) -> None:
        self.product = ProductEnv(ldba, lmap, num_envs=num_envs, config=config)
        self.num_envs = num_envs
        self.single_observation_space = observation_space_for(self.product)
        self.single_action_space = action_space_for(self.product)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Reset all rovers; ``options={"starts": array [N, 2]}`` (metres) fixes the starts."""
        if seed is not None:
            self._np_random, self._np_random_seed = gymnasium.utils.seeding.np_random(seed)
        starts = None if not options or "starts" not in options else options["starts"]
        obs, q = self.product.reset(
            seed=None if seed is None else _seed_from(self.np_random), starts=starts
        )
        return {"state": obs, "q": q}, {"resets": self.product.resets.copy()}

    def step(
        self, actions: Any
    ) -> tuple[dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step all rovers and reset the finished ones (same-step autoreset)."""
        heading, eps = _split(self.product, actions, self.num_envs)
        st = self.product.step(heading, eps)
        done = st.terminated | st.truncated
        infos: dict[str, Any] = {"success": st.success, "q": st.q, **st.info}
        obs = {"state": st.obs, "q": st.q}
        if done.any():
            infos["final_obs"] = obs
            infos["_final_obs"] = done
            new_obs, new_q = self.product.reset_done(done)
            obs = {"state": new_obs, "q": new_q}
        return obs, st.reward, st.terminated, st.truncated, infos
