"""Gymnasium's side of rrs-sim's parity test (tests/parity.rs runs it with the venv's python).

Usage: python parity.py ENV_ID STATES ACTIONS TERMS

ENV_ID   a Gymnasium id, e.g. Hopper-v5 (made with gym.make: the v5 defaults and TimeLimit)
STATES   text file, lines in pairs: qpos, then qvel, comma-separated; episode k starts from
         pair k modulo the number of pairs (reset(seed=k), then set_state)
ACTIONS  text file, one comma-separated action per line, applied in order; after a step that
         terminates or truncates, the next episode starts
TERMS    comma-separated names of the reward terms to print, from the step's info

Prints, comma-separated, one line per episode start and per step:
  reset,EPISODE,OBS...
  step,STEP,REWARD,TERMS...,TERMINATED,TRUNCATED,OBS...
with every float in Python's repr (it round-trips exactly).
"""

import sys

import gymnasium as gym
import numpy as np


def read_rows(path):
    with open(path) as f:
        return [np.array([float(x) for x in line.split(",")]) for line in f if line.strip()]


def fmt(values):
    return ",".join(repr(float(v)) for v in values)


def main():
    env_id, states_path, actions_path, terms = sys.argv[1:5]
    terms = terms.split(",")
    rows = read_rows(states_path)
    states = list(zip(rows[0::2], rows[1::2]))
    actions = read_rows(actions_path)
    env = gym.make(env_id)
    out = sys.stdout

    def start(episode):
        env.reset(seed=episode)
        qpos, qvel = states[episode % len(states)]
        env.unwrapped.set_state(qpos, qvel)
        obs = env.unwrapped._get_obs()
        out.write(f"reset,{episode},{fmt(obs)}\n")

    episode = 0
    start(episode)
    for i, action in enumerate(actions):
        obs, reward, terminated, truncated, info = env.step(action)
        out.write(
            f"step,{i},{fmt([reward] + [info[t] for t in terms])},"
            f"{int(terminated)},{int(truncated)},{fmt(obs)}\n"
        )
        if terminated or truncated:
            episode += 1
            start(episode)
    env.close()


if __name__ == "__main__":
    main()
