"""Optional input/output layer of the PPO agent: footholds sorted by slope.

The env lists its candidate footholds in a fixed order (0 nearest); which one is flattest
changes every step. With ``SortedFootholds`` the agent sees the candidates' slopes in
ascending order, and its foothold action picks a *rank* (-1: the flattest), which the layer
maps back to the env's candidate index. Nothing else changes: the agent still has to learn
which rank to take, the sinkage to expect (from the slope, the load, the gravity and the soil
statistic) and the speed. The same transform is applied by :func:`training.train_ppo.load_agent`
when a model was trained with it (``"sorted_footholds": true`` in its normalisation file).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np


def sort_obs(obs: np.ndarray, k: int, tail: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """``(observation with the first k entries sorted ascending, permutation)``;
    ``perm[rank]`` is the env's candidate index of that rank (stable for ties). ``tail``: the
    last k entries are per-candidate too (the env's ``observe_nominal``) and follow the same
    permutation."""
    obs = np.asarray(obs, dtype=np.float32)
    perm = np.argsort(obs[:k], kind="stable")
    out = obs.copy()
    out[:k] = obs[:k][perm]
    if tail:
        out[-k:] = obs[-k:][perm]
    return out, perm


def unsort_action(action: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """Map the agent's rank action (entry 0) to the env's candidate index action."""
    a = np.asarray(action, dtype=np.float32).copy()
    k = len(perm)
    a0 = float(np.clip(a[0], -1.0, 1.0))
    rank = min(int((a0 + 1.0) * 0.5 * k), k - 1)
    a[0] = -1.0 + (2.0 * int(perm[rank]) + 1.0) / k
    return a


class SortedFootholds(gym.Wrapper):
    """Candidates sorted by slope in the observation; the foothold action is a rank."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self._k = int(env.unwrapped.n_candidates)
        self._tail = bool(getattr(env.unwrapped, "observe_nominal", False))
        self._perm = np.arange(self._k)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        obs, self._perm = sort_obs(obs, self._k, self._tail)
        return obs, info

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(unsort_action(action, self._perm))
        obs, self._perm = sort_obs(obs, self._k, self._tail)
        return obs, r, term, trunc, info


#: the ratio range of :class:`NominalRelative`'s expected-sinkage action: nominal / R to x R
RELATIVE_RANGE = 3.0


def relative_to_absolute(action: np.ndarray, env) -> np.ndarray:
    """The env's action for an agent's action whose expected-sinkage entry is a ratio to the
    nominal sinkage of the foothold and speed it chose: ``nominal x R**a1`` (R =
    :data:`RELATIVE_RANGE`), the foothold and speed unchanged. Where the nominal model fails
    the slope, the largest expected sinkage."""
    u = env.unwrapped
    a = np.asarray(action, dtype=np.float32).copy()
    idx, _, speed = u.decode_action(a)
    a1 = float(np.clip(a[1], -1.0, 1.0))
    z = u.nominal_sinkage_mm(idx, speed) * RELATIVE_RANGE ** a1
    a[1] = u.action_for(idx, z, speed)[1]
    return a


class NominalRelative(gym.Wrapper):
    """The expected-sinkage action as a ratio to the nominal model's sinkage of the chosen
    foothold and speed (:func:`relative_to_absolute`). The agent then learns a correction
    (the soil's, and where the model is off) rather than the sinkage itself: on a steep
    foothold it rarely steps on, the nominal model carries the depth and the agent's ratio
    carries over from the footholds it knows."""

    def step(self, action):
        return self.env.step(relative_to_absolute(action, self.env))


def agent_wrapper(sorted_footholds: bool, nominal_relative: bool):
    """The agent's input/output layer as one ``wrapper_class`` (None: the bare env):
    :class:`NominalRelative` inside, :class:`SortedFootholds` outside (the rank is mapped to
    a candidate before the ratio is read against its nominal sinkage)."""
    if not (sorted_footholds or nominal_relative):
        return None

    def wrap(env: gym.Env) -> gym.Env:
        if nominal_relative:
            env = NominalRelative(env)
        return SortedFootholds(env) if sorted_footholds else env

    return wrap


class GaitCurriculum(gym.Wrapper):
    """Training only: while ``soft`` is True, a footstep whose error exceeds the gait tolerance
    does not end the episode (its reward, with the -10 penalty and no progress reward, is
    unchanged); a failed slope still does. Early in training the agent otherwise almost never
    sees the second footstep of an episode on the soil it mispredicted, so it settles on one
    soil (the nominal planner's local optimum). ``train_ppo`` sets ``soft`` to False for the
    rest of training after ``curriculum_frac`` of it; evaluation never uses this wrapper."""

    def __init__(self, env: gym.Env, soft: bool = True):
        super().__init__(env)
        self.soft = bool(soft)
        self._n = 0
        self._max = int(env.unwrapped.max_steps)

    def reset(self, **kwargs):
        self._n = 0
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        self._n += 1
        if self.soft and term and info.get("gait_exceeded") and not info.get("failed"):
            term = False
            trunc = self._n >= self._max
        return obs, r, term, trunc, info
