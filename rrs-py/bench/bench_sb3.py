"""Benchmarks of rrs.sb3.RRSReplayBuffer, side by side, one run (not a test: timings only).

1. ``sample(256)`` of RRSReplayBuffer against SB3's ReplayBuffer, both holding 10^6 Hopper-v5
   shaped transitions (goal: at most 5% slower).
   Also the same RRS buffer sampled with its shaping hook removed, which isolates what RRS
   adds from the memory layout of two different 10^6-transition buffers.
2. The statistics' update per ``add``: rrs-std's exact statistics under eviction
   (``ReplayStats.push`` of one reward) against the paper's method, recomputing mean, std, min
   and max over the buffer's 10^6 rewards (goal: at least 1000x faster).

Each figure is the median of rounds that alternate the two sides (so that a busy machine
slows both alike), torch on one thread. Usage:

    python rrs-py/bench/bench_sb3.py [--size 1000000] [--rounds 15]
"""

import argparse
import statistics
import time

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from rrs.sb3 import RRSReplayBuffer


def filled(cls, size, rng, **kwargs):
    """A full buffer of `size` transitions (written directly: only sampling is timed)."""
    obs = spaces.Box(-np.inf, np.inf, (11,), np.float32)
    act = spaces.Box(-1.0, 1.0, (3,), np.float32)
    buf = cls(size, obs, act, device="cpu", n_envs=1, **kwargs)
    buf.observations[:] = rng.normal(size=buf.observations.shape)
    buf.next_observations[:] = rng.normal(size=buf.next_observations.shape)
    buf.actions[:] = rng.uniform(-1, 1, size=buf.actions.shape)
    buf.rewards[:] = rng.normal(1.0, 1.0, size=buf.rewards.shape)
    buf.dones[:] = rng.random(buf.dones.shape) < 0.001
    if isinstance(buf, RRSReplayBuffer):
        buf.rrs_stats.push(buf.rewards.ravel())
    buf.pos, buf.full = 0, True
    return buf


def unhooked(fn, hook):
    """`fn()` with RRSReplayBuffer's reward hook replaced by SB3's identity."""
    RRSReplayBuffer._normalize_reward = lambda self, reward, env=None: reward
    try:
        return fn()
    finally:
        RRSReplayBuffer._normalize_reward = hook


def per_call(fn, calls):
    start = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - start) / calls


def alternate(a, b, calls, rounds):
    ta, tb = [], []
    for _ in range(rounds):
        ta.append(per_call(a, calls))
        tb.append(per_call(b, calls))
    return statistics.median(ta), statistics.median(tb)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args()
    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    sb3_buf = filled(ReplayBuffer, args.size, rng)
    rrs_buf = filled(RRSReplayBuffer, args.size, np.random.default_rng(0))
    np.random.seed(0)

    t_sb3, t_rrs = alternate(lambda: sb3_buf.sample(256), lambda: rrs_buf.sample(256), 300, args.rounds)
    print(f"sample(256) at {args.size} transitions (median of {args.rounds} rounds)")
    print(f"  SB3 ReplayBuffer     {t_sb3 * 1e6:9.1f} us")
    print(f"  RRSReplayBuffer      {t_rrs * 1e6:9.1f} us   ratio {t_rrs / t_sb3:.3f} (goal <= 1.05)")
    # The same RRS buffer (the same memory) sampled without its shaping hook: what RRS adds.
    plain = lambda: ReplayBuffer.sample(rrs_buf, 256)  # noqa: E731
    hook = RRSReplayBuffer._normalize_reward
    t_rrs2, t_plain = alternate(
        lambda: rrs_buf.sample(256), lambda: unhooked(plain, hook), 300, args.rounds
    )
    print(f"  same RRS buffer, no shaping {t_plain * 1e6:6.1f} us   RRS {t_rrs2 * 1e6:.1f} us: ratio {t_rrs2 / t_plain:.3f}")
    stats = rrs_buf.rrs_stats
    rewards = rrs_buf.rewards
    one = np.array([0.5], dtype=np.float32)

    def recompute():  # the paper's method: the buffer's statistics from scratch
        r = rewards[: args.size]
        return r.mean(), r.std(), r.min(), r.max()

    t_push, t_recompute = alternate(lambda: stats.push(one), recompute, 20, args.rounds)
    print(f"statistics update per add at {args.size} rewards")
    print(f"  recompute (paper)    {t_recompute * 1e6:9.1f} us")
    print(f"  ReplayStats.push     {t_push * 1e6:9.3f} us   speed-up {t_recompute / t_push:,.0f}x (goal >= 1000x)")


if __name__ == "__main__":
    main()
