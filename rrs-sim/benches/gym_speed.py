"""Gymnasium's side of rrs-sim's env_speed benchmark (benches/env_speed.rs runs it).

Usage: python gym_speed.py ENV_ID STEPS ROUNDS

Steps gym.make(ENV_ID) STEPS times with uniform random actions drawn beforehand (seeded),
resetting when an episode ends, ROUNDS times; prints the best rate in env steps per second.
"""

import sys
import time

import gymnasium as gym
import numpy as np


def main():
    env_id, steps, rounds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    env = gym.make(env_id)
    space = env.action_space
    rng = np.random.default_rng(0)
    actions = rng.uniform(space.low, space.high, size=(steps, space.shape[0])).astype(np.float64)
    best = 0.0
    for r in range(rounds):
        env.reset(seed=r)
        start = time.perf_counter()
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        best = max(best, steps / (time.perf_counter() - start))
    print(best)


if __name__ == "__main__":
    main()
