"""Replay buffers R_q per module, split into success and failure experience (appendix C).

Storage is preallocated numpy (SB3 style): one array ``[2, M, capacity, ...]`` per field, split 0
= success, 1 = failure, each (split, module) a FIFO ring. Torch appears only at sampling time,
and one call samples a minibatch for every requested module at once (no loop over modules).

A transition's split is known only when its *segment* ends — the stretch of an episode a rover
spends in one automaton state: reaching another (non-sink) automaton state or the env's success
makes the segment a success, the sink or a time-out a failure. ``SegmentStager`` holds each
rover's open segment and flushes it into the right split when it closes.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch

__all__ = ["FAILURE", "SUCCESS", "Batch", "ModuleReplay", "SegmentStager", "n_step"]

SUCCESS, FAILURE = 0, 1


class Batch(NamedTuple):
    """A minibatch per module: every field shaped [M', B, ...] (torch)."""

    obs: torch.Tensor
    q: torch.Tensor
    action: torch.Tensor
    reward: torch.Tensor
    next_obs: torch.Tensor
    next_q: torch.Tensor
    terminal: torch.Tensor
    steps: torch.Tensor  # k of an n-step transition: the target discounts V' by γ^k


_FIELDS = ("obs", "q", "action", "reward", "next_obs", "next_q", "terminal", "steps")


class ModuleReplay:
    """Success / failure FIFO rings for M modules, sampled at a fixed success fraction."""

    def __init__(
        self,
        num_modules: int,
        capacity: int,
        obs_dim: int,
        action_dim: int = 2,
        *,
        split: bool = True,
        success_fraction: float = 0.5,
        split_min: int = 0,
    ) -> None:
        self.num_modules, self.capacity = num_modules, capacity
        self.split, self.success_fraction, self.split_min = split, success_fraction, split_min
        shape = (2, num_modules, capacity)
        # np.zeros is lazily committed by the OS: unused capacity costs no memory.
        self.obs = np.zeros((*shape, obs_dim), np.float32)
        self.q = np.zeros(shape, np.int64)
        self.action = np.zeros((*shape, action_dim), np.float32)
        self.reward = np.zeros(shape, np.float32)
        self.next_obs = np.zeros((*shape, obs_dim), np.float32)
        self.next_q = np.zeros(shape, np.int64)
        self.terminal = np.zeros(shape, np.float32)
        self.steps = np.zeros(shape, np.float32)
        self.pos = np.zeros((2, num_modules), np.int64)
        self.size = np.zeros((2, num_modules), np.int64)

    def sizes(self) -> np.ndarray:
        """Samples held per module (both splits), int64 [M]."""
        return self.size.sum(axis=0)

    def add(self, split: int, module: int, **arrays: np.ndarray) -> None:
        """Append n transitions (fields of ``Batch``, leading dim n) to one ring, FIFO."""
        split = split if self.split else SUCCESS
        n = len(arrays["reward"])
        if n == 0:
            return
        if n > self.capacity:
            arrays = {k: v[-self.capacity :] for k, v in arrays.items()}
            n = self.capacity
        start = int(self.pos[split, module])
        idx = (start + np.arange(n)) % self.capacity
        for name in _FIELDS:
            getattr(self, name)[split, module, idx] = arrays[name]
        self.pos[split, module] = (start + n) % self.capacity
        self.size[split, module] = min(self.capacity, int(self.size[split, module]) + n)

    def sample(
        self,
        modules: np.ndarray,
        batch_size: int,
        rng: np.random.Generator,
        device: torch.device,
    ) -> Batch:
        """B transitions for each module in ``modules`` (each must hold data), one vectorised draw.

        ``round(B·success_fraction)`` come from the success ring, the rest from the failure
        ring, once the failure ring holds ``split_min`` samples (and the success ring any); before
        that, each ring in proportion to its size (so an empty ring gives nothing). Rare
        successes are what the split exists to replay; a near-empty failure ring replayed at a
        fixed share would make the module pessimistic everywhere.
        """
        sizes = self.size[:, modules]  # [2, M']
        n_succ = round(batch_size * self.success_fraction) if self.split else batch_size
        prop = np.rint(batch_size * sizes[0] / np.maximum(sizes.sum(axis=0), 1)).astype(np.int64)
        fixed = (sizes[0] >= 1) & (sizes[1] >= max(self.split_min, 1))
        n_succ_m = np.where(fixed | (not self.split), n_succ, prop)
        which = (np.arange(batch_size)[None, :] >= n_succ_m[:, None]).astype(np.int64)  # [M', B]
        ring = sizes[which, np.arange(len(modules))[:, None]]
        idx = (rng.random(which.shape) * ring).astype(np.int64)
        # one flat row index into [2·M·capacity] rows: np.take on it is several times faster
        # than indexing with three arrays, for every field
        flat = (which * self.num_modules + modules[:, None]) * self.capacity + idx
        out = {
            name: torch.as_tensor(_rows(getattr(self, name), flat), device=device)
            for name in _FIELDS
        }
        return Batch(**out)

    def state(self) -> dict[str, np.ndarray]:
        """The filled part of every ring plus the pointers (for a checkpoint)."""
        top = int(self.size.max()) if self.size.size else 0
        st = {name: getattr(self, name)[:, :, :top].copy() for name in _FIELDS}
        st["pos"], st["size"] = self.pos.copy(), self.size.copy()
        return st

    def load(self, state: dict[str, np.ndarray]) -> None:
        """Restore from ``state()``."""
        top = state["reward"].shape[2]
        for name in _FIELDS:
            getattr(self, name)[:, :, :top] = state[name]
        self.pos[...] = state["pos"]
        self.size[...] = state["size"]


def n_step(segment: dict[str, np.ndarray], n: int, gamma: float) -> dict[str, np.ndarray]:
    """The segment's one-step transitions as n-step ones (Sutton & Barto, 2018, Sec. 7.1).

    Transition t gets R = Σ_{i<k} γ^i r_{t+i} and the next state, terminal flag and automaton
    state of transition t + k − 1, with k = min(n, T − t): windows never cross the segment's
    end, so a bootstrap never skips an automaton-state change (the target reads q''s module).
    """
    reward = segment["reward"]
    t_len = len(reward)
    t = np.arange(t_len)
    k = np.minimum(n, t_len - t)
    i = np.arange(n)
    idx = np.minimum(t[:, None] + i[None, :], t_len - 1)
    weight = np.where(i[None, :] < k[:, None], gamma ** i[None, :], 0.0)
    last = t + k - 1
    out = dict(segment)
    out["reward"] = (reward[idx] * weight).sum(axis=1).astype(np.float32)
    for name in ("next_obs", "next_q", "terminal"):
        out[name] = segment[name][last]
    out["steps"] = k.astype(np.float32)
    return out


def _rows(field: np.ndarray, flat: np.ndarray) -> np.ndarray:
    """field[split, module, slot] at flat = (split·M + module)·capacity + slot, shaped
    flat.shape + the field's own trailing shape."""
    rows = field.reshape(-1, *field.shape[3:])
    return np.take(rows, flat, axis=0)


class SegmentStager:
    """Each rover's open segment (transitions since it entered its current automaton state)."""

    def __init__(
        self,
        num_envs: int,
        obs_dim: int,
        action_dim: int = 2,
        length: int = 256,
        *,
        n: int = 1,
        gamma: float = 0.99,
    ) -> None:
        self.num_envs, self.length = num_envs, length
        self.n, self.gamma = n, gamma
        self.data = {
            "obs": np.zeros((num_envs, length, obs_dim), np.float32),
            "q": np.zeros((num_envs, length), np.int64),
            "action": np.zeros((num_envs, length, action_dim), np.float32),
            "reward": np.zeros((num_envs, length), np.float32),
            "next_obs": np.zeros((num_envs, length, obs_dim), np.float32),
            "next_q": np.zeros((num_envs, length), np.int64),
            "terminal": np.zeros((num_envs, length), np.float32),
        }
        self.count = np.zeros(num_envs, np.int64)

    def push(self, rovers: np.ndarray, **arrays: np.ndarray) -> None:
        """Append one transition for each rover in ``rovers`` (fields indexed like rovers)."""
        if len(rovers) == 0:
            return
        if int(self.count[rovers].max()) >= self.length:
            self._grow()
        pos = self.count[rovers]
        for name, arr in self.data.items():
            arr[rovers, pos] = arrays[name]
        self.count[rovers] += 1

    def _grow(self) -> None:
        """Double the segment length (a segment can be as long as an episode)."""
        for name, arr in self.data.items():
            pad = np.zeros_like(arr)
            self.data[name] = np.concatenate([arr, pad], axis=1)
        self.length *= 2

    def flush(self, rover: int, split: int, module: int, replay: ModuleReplay) -> int:
        """Move rover's open segment into ``replay`` (split, module) as n-step transitions;
        returns its length."""
        n = int(self.count[rover])
        if n:
            segment = {k: v[rover, :n] for k, v in self.data.items()}
            replay.add(split, module, **n_step(segment, self.n, self.gamma))
        self.count[rover] = 0
        return n

    def state(self) -> dict[str, np.ndarray]:
        """Open segments, for a checkpoint."""
        top = int(self.count.max()) if len(self.count) else 0
        st = {k: v[:, :top].copy() for k, v in self.data.items()}
        st["count"] = self.count.copy()
        return st

    def load(self, state: dict[str, np.ndarray]) -> None:
        """Restore from ``state()``."""
        top = state["reward"].shape[1]
        while self.length < top:
            self._grow()
        for k, v in self.data.items():
            v[:, :top] = state[k]
        self.count[...] = state["count"]
