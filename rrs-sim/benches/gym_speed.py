"""Gymnasium's side of rrs-sim's env_speed benchmark (benches/env_speed.rs runs it).

Usage: python gym_speed.py ENV_ID STEPS ROUNDS CHUNK

Steps gym.make(ENV_ID) STEPS times with uniform random actions drawn beforehand (seeded),
resetting when an episode ends; does so ROUNDS times from the same seed (the same trajectory),
timing each CHUNK steps; prints STEPS over the sum of each chunk's fastest time, in env steps
per second (the same estimate as env_speed.rs makes for the Rust side).
"""

import sys
import time

import gymnasium as gym
import numpy as np


def main():
    env_id, steps, rounds, chunk = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    env = gym.make(env_id)
    space = env.action_space
    rng = np.random.default_rng(0)
    actions = rng.uniform(space.low, space.high, size=(steps, space.shape[0])).astype(np.float64)
    chunks = [actions[i : i + chunk] for i in range(0, steps, chunk)]
    best = [float("inf")] * len(chunks)
    for _ in range(rounds):
        env.reset(seed=0)
        for c, part in enumerate(chunks):
            start = time.perf_counter()
            for action in part:
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    env.reset()
            best[c] = min(best[c], time.perf_counter() - start)
    print(steps / sum(best))


if __name__ == "__main__":
    main()
