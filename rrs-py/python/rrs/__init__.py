"""Rational Reward Shaping (RRS) for Python.

The Rust core (``rrs-core``) and the exact replay statistics of ``rrs-std``, for NumPy
reward arrays:

* :class:`Shaper`: one reward stream (running or windowed statistics), in float32, float64 or
  the fixed-point types that firmware runs (``"i16f16"``, ``"i32f32"``).
* :class:`ReplayStats`: the exact statistics of a replay buffer's rewards as the ring wraps,
  and the shaping of sampled batches with them.
* :mod:`rrs.sb3`: ``RRSReplayBuffer``, a drop-in Stable-Baselines3 replay buffer.
* :mod:`rrs.wrappers`: ``RRSReward`` and ``RRSRewardVector``, Gymnasium wrappers shaped like
  ``NormalizeReward``.

Example:

>>> import numpy as np, rrs
>>> shaper = rrs.Shaper("float32", alpha=1.0)
>>> shaped = shaper.step(np.array([0.5, 1.0, -0.25], dtype=np.float32))
>>> bool((shaped > 0).all())
True
"""

from rrs._rrs import ReplayStats, Shaper, __version__

__all__ = ["ReplayStats", "Shaper", "__version__"]
