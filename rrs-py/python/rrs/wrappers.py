"""Gymnasium wrappers that shape rewards with RRS, for learners without a replay buffer.

Shaped like Gymnasium's ``NormalizeReward``: the statistics are those of every reward seen so
far (or of the last ``window`` rewards), updated at each step unless frozen with
``update_running_stats = False``.

>>> import gymnasium as gym
>>> from rrs.wrappers import RRSReward
>>> env = RRSReward(gym.make("CartPole-v1"), alpha=1.0)
>>> _ = env.reset(seed=0)
>>> _, reward, *_ = env.step(0)
>>> reward > 0
True
"""

from typing import Any, SupportsFloat, Tuple

import gymnasium as gym
import numpy as np
from gymnasium.vector import VectorEnv, VectorWrapper

from rrs._rrs import Shaper

__all__ = ["RRSReward", "RRSRewardVector"]


class RRSReward(gym.Wrapper, gym.utils.RecordConstructorArgs):
    """Replaces each reward by its RRS shaping: observe it, then shape it with the statistics
    and alpha after it (rrs-core's stream step), in float64 by default.

    Keyword options are those of :class:`rrs.Shaper` (``alpha``, ``alpha_window``,
    ``alpha_min``, ``alpha_max``, ``scale``, ``eps``, ``activation``, ``window``,
    ``dtype``). Set ``update_running_stats = False`` to freeze the statistics (evaluation):
    rewards are then shaped without being observed. The state pickles with the wrapper, and
    ``self.shaper.save(path)`` writes it alone.
    """

    def __init__(self, env: gym.Env, *, dtype: str = "float64", **options: Any) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, dtype=dtype, **options)
        gym.Wrapper.__init__(self, env)
        self.shaper = Shaper(dtype, **options)
        self._update = True

    @property
    def update_running_stats(self) -> bool:
        """Whether each step's reward is added to the statistics."""
        return self._update

    @update_running_stats.setter
    def update_running_stats(self, value: bool) -> None:
        self._update = bool(value)

    def step(self, action: Any) -> Tuple[Any, SupportsFloat, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        r = np.array([float(reward)], dtype=np.float64)
        shaped = self.shaper.step(r) if self._update else self.shaper.shape(r)
        return obs, float(shaped[0]), terminated, truncated, info


class RRSRewardVector(VectorWrapper):
    """The vector-env version of :class:`RRSReward`: one shaper for all sub-environments,
    whose rewards are observed and shaped in sub-environment order at each step.

    As Gymnasium's vector ``NormalizeReward`` does, the reward of an autoreset step (0) is
    observed like any other.
    """

    def __init__(self, env: VectorEnv, *, dtype: str = "float64", **options: Any) -> None:
        super().__init__(env)
        self.shaper = Shaper(dtype, **options)
        self._update = True

    @property
    def update_running_stats(self) -> bool:
        """Whether each step's rewards are added to the statistics."""
        return self._update

    @update_running_stats.setter
    def update_running_stats(self, value: bool) -> None:
        self._update = bool(value)

    def step(self, actions: Any) -> Tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict]:
        obs, rewards, terminated, truncated, info = self.env.step(actions)
        r = np.asarray(rewards, dtype=np.float64).ravel()
        shaped = self.shaper.step(r) if self._update else self.shaper.shape(r)
        return obs, shaped.reshape(np.shape(rewards)), terminated, truncated, info


