"""``RRSReplayBuffer``: Stable-Baselines3's ``ReplayBuffer`` with RRS.

The buffer stores raw rewards, as SB3's does, and keeps rrs-std's exact statistics of the
rewards it holds (rewards that the ring overwrites leave them). Sampled rewards are shaped
with the statistics and alpha of that moment, as rrs-std's learner step does:

>>> from stable_baselines3 import TD3                         # doctest: +SKIP
>>> from rrs.sb3 import RRSReplayBuffer
>>> model = TD3("MlpPolicy", "Hopper-v5", replay_buffer_class=RRSReplayBuffer,
...             replay_buffer_kwargs={"alpha": "auto"})        # doctest: +SKIP

Also usable wherever SB3-style buffers are built by hand (CleanRL):
``RRSReplayBuffer(buffer_size, observation_space, action_space, device, n_envs=...,
handle_timeout_termination=False, alpha=1.0)``.
"""

from typing import Any, Dict, List, Optional, Union

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.type_aliases import ReplayBufferSamples
from stable_baselines3.common.vec_env import VecNormalize

from rrs._rrs import ReplayStats

__all__ = ["RRSReplayBuffer"]

_NORM_REWARD = "RRSReplayBuffer shapes raw rewards: use VecNormalize(norm_reward=False)"


class RRSReplayBuffer(ReplayBuffer):
    """SB3's ``ReplayBuffer`` whose sampled rewards are shaped by RRS.

    The first arguments are SB3's. The RRS options: ``variant`` (``"rrs"``, ``"normalize"``,
    ``"centering"``, ``"none"``), ``alpha`` (``"auto"`` or a number), ``alpha_window``,
    ``alpha_min``, ``alpha_max``, ``scale``, ``eps``, ``activation`` (see
    :class:`rrs.ReplayStats`). ``self.rrs_stats`` holds the statistics: their capacity is
    ``buffer_size * n_envs`` rewards, pushed in the order SB3 stores them, so they are always
    those of the rewards the buffer holds. The alpha rule steps once per reward stored.

    Rewards that are NaN or infinite are refused with ``ValueError`` before anything is
    stored. ``VecNormalize`` with ``norm_reward=True`` cannot be combined with it (RRS shapes
    raw rewards). Pickles (and so ``model.save_replay_buffer``) with its statistics.
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: Union[th.device, str] = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        *,
        variant: str = "rrs",
        alpha: Union[str, float] = "auto",
        alpha_window: int = 100_000,
        alpha_min: float = 0.5,
        alpha_max: float = 1.0,
        scale: str = "max",
        eps: Optional[float] = None,
        activation: Optional[str] = None,
    ) -> None:
        # The statistics first: bad options fail before SB3 allocates the arrays.
        stats = ReplayStats(
            max(buffer_size // n_envs, 1) * n_envs,
            "float32",
            variant=variant,
            alpha=alpha,
            alpha_window=alpha_window,
            alpha_min=alpha_min,
            alpha_max=alpha_max,
            scale=scale,
            eps=eps,
            activation=activation,
        )
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device=device,
            n_envs=n_envs,
            optimize_memory_usage=optimize_memory_usage,
            handle_timeout_termination=handle_timeout_termination,
        )
        assert stats.capacity == self.buffer_size * self.n_envs
        self.rrs_stats = stats

    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: List[Dict[str, Any]],
    ) -> None:
        # Statistics first, so that a refused reward leaves both untouched.
        self.rrs_stats.push(self._rrs_rewards(reward))
        super().add(obs, next_obs, action, reward, done, infos)

    def _rrs_rewards(self, reward: Any) -> np.ndarray:
        """The rewards of one ``add`` for the statistics: one per environment, as SB3 stores
        them. A VecEnv's ``(n_envs,)`` float32 or float64 array goes in as it is (rrs rounds
        float64 to float32 as NumPy's assignment does), anything else is converted first."""
        if (
            type(reward) is np.ndarray
            and reward.shape == (self.n_envs,)
            and reward.dtype.char in "fd"
        ):
            return reward
        return np.asarray(reward, dtype=np.float32).reshape(self.n_envs)

    def _get_samples(  # type: ignore[override]
        self, batch_inds: np.ndarray, env: Optional[VecNormalize] = None
    ) -> ReplayBufferSamples:
        """SB3's ``ReplayBuffer._get_samples`` (stable-baselines3 2.x), its lines unchanged
        but one: the reward column, SB3's ``self._normalize_reward(self.rewards[batch_inds,
        env_indices].reshape(-1, 1), env)``, comes from ``rrs_stats.shape_at``, which reads
        the same rewards and shapes them in the same call (bit for bit what the gather and
        the hook below give). Indices other than int64 arrays take SB3's gather and the hook."""
        if env is not None and getattr(env, "norm_reward", False):
            raise ValueError(_NORM_REWARD)
        env_indices = np.random.randint(0, high=self.n_envs, size=(len(batch_inds),))
        if self.optimize_memory_usage:
            next_obs = self._normalize_obs(
                self.observations[(batch_inds + 1) % self.buffer_size, env_indices, :], env
            )
        else:
            next_obs = self._normalize_obs(self.next_observations[batch_inds, env_indices, :], env)
        try:
            rewards = self.rrs_stats.shape_at(self.rewards, batch_inds, env_indices)
        except TypeError:
            rewards = self._normalize_reward(
                self.rewards[batch_inds, env_indices].reshape(-1, 1), env
            )
        data = (
            self._normalize_obs(self.observations[batch_inds, env_indices, :], env),
            self.actions[batch_inds, env_indices, :],
            next_obs,
            # Only use dones that are not due to timeouts (SB3's comment)
            (
                self.dones[batch_inds, env_indices]
                * (1 - self.timeouts[batch_inds, env_indices])
            ).reshape(-1, 1),
            rewards,
        )
        return ReplayBufferSamples(*tuple(map(self.to_torch, data)))

    def _normalize_reward(  # type: ignore[override]
        self, reward: np.ndarray, env: Optional[VecNormalize] = None
    ) -> np.ndarray:
        """SB3's reward hook: the sampled raw rewards (float32, ``(batch, 1)``, a fresh copy
        made by SB3's indexing) shaped in place with the statistics now. ``_get_samples``
        calls it only for indices that ``shape_at`` does not take."""
        if env is not None and getattr(env, "norm_reward", False):
            raise ValueError(_NORM_REWARD)
        if not reward.flags.c_contiguous:  # not what SB3 passes: a new array, then
            return self.rrs_stats.shape(reward.ravel()).reshape(reward.shape)
        flat = reward.reshape(-1)  # a view of `reward`
        self.rrs_stats.shape(flat, out=flat)
        return reward

    def reset(self) -> None:
        super().reset()
        if hasattr(self, "rrs_stats"):
            self.rrs_stats.clear()
