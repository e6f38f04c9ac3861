"""Benchmarks of rrs.sb3.RRSReplayBuffer, side by side, one run (not a test: timings only).

1. ``sample(256)`` of RRSReplayBuffer against SB3's ReplayBuffer, both holding the same 10^6
   Hopper-v5 shaped transitions (goal: at most 5% slower), drawing indices from the same
   seeded generator (other seeds for the two sides: over the same memory, rows the other side
   has just read would be in the cache). Two pairings:
   * separate buffers, each with its own 10^6-transition arrays (112 MB), as a user has them;
     their memory placement alone (pages, cache sets) can make one a few percent faster than
     the other whatever the class;
   * the same memory: an RRSReplayBuffer whose arrays are the SB3 buffer's, so that only the
     code path differs (what RRS adds: the reward column read and shaped by
     ``ReplayStats.shape_at`` instead of SB3's gather); also with SB3's own code on the RRS
     buffer (no shaping: the method's bias), with the rational activation instead of the exact
     one (the default in floats), and the previous path (SB3's gather, then RRS's reward hook
     shaping the column in place).
   Also the reward column's own time, inside sample and alone.
2. The statistics' update per ``add`` at 10^6 rewards: rrs-std's exact statistics under eviction
   (``ReplayStats.push`` of one reward, and as ``RRSReplayBuffer.add`` does it, with its check
   of SB3's reward argument) against the paper's method, recomputing mean, std, min
   and max over the buffer's 10^6 rewards (goal: at least 1000x faster).

Each figure is the median (and the minimum) of short blocks that alternate the sides, so that
a busy machine slows both alike; torch on one thread. The sampling is timed twice: in pairs
(SB3 and one RRS side alternating, one pairing after the other) and with every side interleaved
in each round (in a shuffled order), so that a state of the machine that lasts through one
pairing (seconds) weighs on every side alike. Usage:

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


class WithSB3Code(RRSReplayBuffer):
    """RRSReplayBuffer sampling with SB3's own ``_get_samples`` and reward hook (the identity):
    SB3's code path on this object, its memory and attributes."""

    _get_samples = ReplayBuffer._get_samples

    def _normalize_reward(self, reward, env=None):
        return reward


class WithHook(RRSReplayBuffer):
    """RRSReplayBuffer sampling with SB3's ``_get_samples`` and RRS's reward hook (SB3's gather,
    then the minibatch shaped in place): the path before ``shape_at``, and still the one taken
    for indices that ``shape_at`` does not take."""

    _get_samples = ReplayBuffer._get_samples


def viewed(buf, cls):
    """`buf` (the same arrays and statistics) as an instance of `cls`."""
    other = object.__new__(cls)
    other.__dict__ = buf.__dict__
    return other


class TimedStats:
    """Forwards to `ReplayStats`, timing `shape_at` (perf_counter around the call)."""

    def __init__(self, stats, times):
        self.stats, self.times = stats, times

    def shape_at(self, rewards, rows, cols):
        start = time.perf_counter()
        out = self.stats.shape_at(rewards, rows, cols)
        self.times.append(time.perf_counter() - start)
        return out


def own_times(shared, rational, rounds):
    """The reward column's own time (perf_counter around it, median) inside sample(256) and
    alone (outside sample, 256 rows of the same arrays): ``shape_at`` with the exact and the
    rational activation, the previous path's reward hook (on SB3's freshly gathered column),
    and alone the SB3 gather ``rewards[rows, cols].reshape(-1, 1)`` that shape_at takes over."""
    times = []

    def timed_hook(self, reward, env=None):
        start = time.perf_counter()
        out = RRSReplayBuffer._normalize_reward(self, reward, env)
        times.append(time.perf_counter() - start)
        return out

    hooked = viewed(shared, type("TimedHook", (WithHook,), {"_normalize_reward": timed_hook}))
    rewards = shared.rewards
    rows = np.random.default_rng(1).integers(0, shared.buffer_size, 256)
    cols = np.zeros(256, np.int64)

    def timing(fn):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)

    cases = [
        ("shape_at, exact (the default)", shared,
         lambda: shared.rrs_stats.shape_at(rewards, rows, cols)),
        ("shape_at, rational", rational,
         lambda: rational.rrs_stats.shape_at(rewards, rows, cols)),
        ("the previous path's hook, after SB3's gather", hooked, None),
        ("SB3's gather, which shape_at takes over", None,
         lambda: rewards[rows, cols].reshape(-1, 1)),
    ]
    inside, alone = {c[0]: [] for c in cases}, {c[0]: [] for c in cases}
    for r in range(rounds):
        for name, buf, fn in cases:
            if buf is not None:
                stats = buf.rrs_stats
                if buf is not hooked:
                    buf.rrs_stats = TimedStats(stats, times)
                np.random.seed(r)
                times.clear()
                try:
                    for _ in range(20):
                        buf.sample(256)
                finally:
                    buf.rrs_stats = stats
                inside[name].append(statistics.median(times))
            times.clear()
            for _ in range(20):
                if fn is None:  # the hook on a fresh column, as SB3's gather leaves it
                    hooked._normalize_reward(rewards[rows, cols].reshape(-1, 1))
                else:
                    timing(fn)
            alone[name].append(statistics.median(times))
    print("  the reward column's own time (median):")
    for name, _, _ in cases:
        inner = f"{statistics.median(inside[name]) * 1e6:5.1f} us" if inside[name] else "    -   "
        print(f"    {name:46s} inside sample {inner}, alone "
              f"{statistics.median(alone[name]) * 1e6:5.1f} us")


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


def interleaved(sides, rounds, calls):
    """(median, min) per call of each side over `rounds` rounds, each running one block of
    every side in a shuffled order (seeded): every side sees the same periods of the machine,
    and none always follows the same other side. Each block draws its own indices."""
    times = [[] for _ in sides]
    order = np.random.default_rng(20261218)
    for r in range(rounds):
        for i in order.permutation(len(sides)):
            times[i].append(per_call(sides[i], calls, len(sides) * r + int(i)))
    return [(statistics.median(t), min(t)) for t in times]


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
    rational = sharing(sb3_buf, args.size, activation="rational")
    assert rrs_buf.rrs_stats == shared.rrs_stats

    print(f"sample(256) at {args.size} transitions, in pairs: median of {args.rounds} blocks of "
          "20 calls each side (ratio of minima in brackets)")
    print(f"  {'':44s} {'SB3 us':>8s} {'RRS us':>8s}   ratio")
    sample = lambda buf: lambda: buf.sample(256)  # noqa: E731
    pairings = [
        ("separate buffers (own arrays each)", rrs_buf, "goal <= 1.05"),
        ("  the same with SB3's code (no shaping)", viewed(rrs_buf, WithSB3Code),
         "(memory placement, noise)"),
        ("same memory (RRS buffer over SB3's arrays)", shared, "goal <= 1.05"),
        ("  the same with SB3's code (no shaping)", viewed(shared, WithSB3Code),
         "(the method's own bias)"),
        ("  the same, activation='rational'", rational, "goal <= 1.05"),
        ("  the previous path: SB3's gather, RRS hook", viewed(shared, WithHook),
         "(before shape_at)"),
    ]
    for name, buf, goal in pairings:
        base, ours = alternate(sample(sb3_buf), sample(buf), args.rounds, 20)
        row(name, base, ours, goal)
    print(f"the same, all {len(pairings) + 1} sides interleaved in each of {args.rounds} rounds "
          "(shuffled order; ratio of minima in brackets)")
    base, *sides = interleaved([sample(sb3_buf)] + [sample(b) for _, b, _ in pairings],
                               args.rounds, 20)
    for (name, _, goal), ours in zip(pairings, sides):
        row(name, base, ours, goal)
    own_times(shared, rational, args.rounds)
    stats = rrs_buf.rrs_stats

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
