"""Benchmarks of rrs.sb3.RRSReplayBuffer, side by side, one run (not a test: timings only).

1. ``sample(256)`` of RRSReplayBuffer against SB3's ReplayBuffer, both holding the same 10^6
   Hopper-v5 shaped transitions (goal: at most 5% slower), drawing indices from the same
   seeded generator (other seeds for the two sides: over the same memory, rows the other side
   has just read would be in the cache). Two pairings:
   * separate buffers, each with its own 10^6-transition arrays (112 MB), as a user has them;
     their memory placement alone (pages, cache sets) can make one a few percent faster than
     the other whatever the class;
   * the same memory: an RRSReplayBuffer whose arrays are the SB3 buffer's, so that only the
     code path differs (what RRS adds: its reward hook); also with the hook removed, and with
     the rational activation instead of the exact one (the default in floats).
   Also what the hook's work costs alone (``ReplayStats.shape`` of 256 rewards, in place).
2. The statistics' update per ``add`` at 10^6 rewards: rrs-std's exact statistics under eviction
   (``ReplayStats.push`` of one reward, and as ``RRSReplayBuffer.add`` does it, with its check
   of SB3's reward argument) against the paper's method, recomputing mean, std, min
   and max over the buffer's 10^6 rewards (goal: at least 1000x faster).

Each figure is the median (and the minimum) of short blocks that alternate the sides, so that
a busy machine slows both alike; torch on one thread. Usage:

    python rrs-py/bench/bench_sb3.py [--size 1000000] [--rounds 150]
"""

import argparse
import statistics
import time

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer

from rrs import ReplayStats
from rrs.sb3 import RRSReplayBuffer

ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def filled(cls, size, seed, **kwargs):
    """A full buffer of `size` transitions (written directly: only sampling is timed)."""
    rng = np.random.default_rng(seed)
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


def sharing(src, size, **options):
    """An RRSReplayBuffer over `src`'s arrays (same memory), with the statistics of its rewards
    (RRSReplayBuffer's default options, or these)."""
    buf = RRSReplayBuffer(1, src.observation_space, src.action_space, device="cpu")
    buf.buffer_size, buf.pos, buf.full = src.buffer_size, 0, True
    for name in ARRAYS:
        setattr(buf, name, getattr(src, name))
    buf.rrs_stats = ReplayStats(size, "float32", **options)
    buf.rrs_stats.push(src.rewards.ravel())
    return buf


class Unhooked(RRSReplayBuffer):
    """RRSReplayBuffer with SB3's reward hook (the identity) instead of RRS's."""

    def _normalize_reward(self, reward, env=None):
        return reward


def unhooked(buf):
    """`buf` (the same arrays and statistics) without RRS's reward hook."""
    plain = object.__new__(Unhooked)
    plain.__dict__ = buf.__dict__
    return plain


def hook_inside(exact, rational, raw, rounds):
    """The reward hook's own time inside sample(256) (perf_counter around it) and alone, on
    a fresh (256, 1) copy of sampled rewards: exact and rational activation, and a hook that
    does the Python part only (no call into rrs)."""
    def python_only(self, reward, env=None):
        if env is not None and getattr(env, "norm_reward", False):
            raise ValueError
        if not reward.flags.c_contiguous:
            raise ValueError
        reward.reshape(-1)
        return reward

    times = []

    def timed(fn):
        def hook(self, reward, env=None):
            start = time.perf_counter()
            out = fn(self, reward, env)
            times.append(time.perf_counter() - start)
            return out
        return hook

    column = raw.reshape(-1, 1)
    cases = [("exact (the default)", exact, RRSReplayBuffer._normalize_reward),
             ("rational", rational, RRSReplayBuffer._normalize_reward),
             ("the hook's Python only", exact, python_only)]
    inside, alone = {name: [] for name, _, _ in cases}, {name: [] for name, _, _ in cases}
    try:
        for r in range(rounds):
            for name, buf, fn in cases:
                RRSReplayBuffer._normalize_reward = timed(fn)
                np.random.seed(r)
                times.clear()
                for _ in range(20):
                    buf.sample(256)
                inside[name].append(statistics.median(times))
                times.clear()
                for _ in range(20):
                    buf._normalize_reward(column.copy())
                alone[name].append(statistics.median(times))
    finally:
        RRSReplayBuffer._normalize_reward = cases[0][2]
    print("  the hook's own time (median):")
    for name, _, _ in cases:
        print(f"    {name:40s} inside sample {statistics.median(inside[name]) * 1e6:5.1f} us, "
              f"alone {statistics.median(alone[name]) * 1e6:5.1f} us")


def per_call(fn, calls, seed):
    np.random.seed(seed)
    start = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - start) / calls


def alternate(a, b, rounds, calls_a, calls_b=None):
    """(median, min) per call of `a` and of `b` over `rounds` short blocks that alternate them
    (a few milliseconds each, so that a load that comes and goes slows both alike)."""
    ta, tb = [], []
    for r in range(rounds):
        # Other indices for each side: a side drawing the rows that the other has just read
        # would find them in the cache (over the same memory: 5,000 rows, 2 MB, per block).
        ta.append(per_call(a, calls_a, 2 * r))
        tb.append(per_call(b, calls_b or calls_a, 2 * r + 1))
    return (statistics.median(ta), min(ta)), (statistics.median(tb), min(tb))


def row(name, base, ours, goal):
    print(f"  {name:44s} {base[0] * 1e6:8.1f} {ours[0] * 1e6:8.1f}   "
          f"{ours[0] / base[0]:6.3f} ({ours[1] / base[1]:.3f})  {goal}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--rounds", type=int, default=150)
    args = parser.parse_args()
    torch.set_num_threads(1)
    sb3_buf = filled(ReplayBuffer, args.size, 0)
    rrs_buf = filled(RRSReplayBuffer, args.size, 0)
    shared = sharing(sb3_buf, args.size)
    assert rrs_buf.rrs_stats == shared.rrs_stats

    print(f"sample(256) at {args.size} transitions, median of {args.rounds} blocks of 20 calls "
          "(ratio of minima in brackets)")
    print(f"  {'':44s} {'SB3 us':>8s} {'RRS us':>8s}   ratio")
    sample = lambda buf: lambda: buf.sample(256)  # noqa: E731
    base, ours = alternate(sample(sb3_buf), sample(rrs_buf), args.rounds, 20)
    row("separate buffers (own arrays each)", base, ours, "goal <= 1.05")
    base, ours = alternate(sample(sb3_buf), sample(unhooked(rrs_buf)), args.rounds, 20)
    row("  the same without the RRS hook (SB3's)", base, ours, "(memory placement, noise)")
    base, ours = alternate(sample(sb3_buf), sample(shared), args.rounds, 20)
    row("same memory (RRS buffer over SB3's arrays)", base, ours, "goal <= 1.05")
    base, ours = alternate(sample(sb3_buf), sample(unhooked(shared)), args.rounds, 20)
    row("  the same without the RRS hook (SB3's)", base, ours, "(the rest: glue, noise)")
    rational = sharing(sb3_buf, args.size, activation="rational")
    base, ours = alternate(sample(sb3_buf), sample(rational), args.rounds, 20)
    row("  the same, activation='rational'", base, ours, "goal <= 1.05")
    raw = sb3_buf.rewards[np.random.default_rng(1).integers(0, args.size, 256), 0]
    batch = np.empty_like(raw)
    stats = rrs_buf.rrs_stats

    def in_place():  # the hook's work: 256 sampled rewards shaped in place
        batch[:] = raw
        stats.shape(batch, out=batch)

    hook, _ = alternate(in_place, lambda: None, args.rounds, 200)
    print(f"  the hook's shaping alone, outside sample (256 in place): {hook[0] * 1e6:.1f} us "
          f"= {hook[0] / base[0]:.1%} of SB3's sample")
    hook_inside(shared, rational, raw, args.rounds)

    rewards = rrs_buf.rewards[: args.size]
    one = np.array([0.5], dtype=np.float32)
    reward = np.array([0.5], dtype=np.float32)  # what a VecEnv passes to add

    def recompute():  # the paper's method: the buffer's statistics from scratch
        return rewards.mean(), rewards.std(), rewards.min(), rewards.max()

    def add_path():  # RRSReplayBuffer.add's statistics work, its check of the argument included
        stats.push(rrs_buf._rrs_rewards(reward))

    print(f"statistics update per add at {args.size} rewards, median of {args.rounds} blocks "
          "(1 recomputation, 500 pushes; ratio of minima in brackets)")
    print(f"  {'':44s} {'paper us':>8s} {'RRS us':>8s}   speed-up")
    for name, fn in [("ReplayStats.push(one reward)", lambda: stats.push(one)),
                     ("the same as add does it (argument checked)", add_path)]:
        paper, ours = alternate(recompute, fn, args.rounds, 1, 500)
        print(f"  {name:44s} {paper[0] * 1e6:8.1f} {ours[0] * 1e6:8.3f}   "
              f"{paper[0] / ours[0]:6,.0f}x ({paper[1] / ours[1]:,.0f}x)  goal >= 1000x")


if __name__ == "__main__":
    main()
