"""Train SB3's TD3 on Hopper-v5 with RRS(auto) through rrs.sb3.RRSReplayBuffer.

    python rrs-py/examples/td3_hopper.py --steps 20000 --seed 0

The buffer keeps the exact statistics of the rewards it holds and shapes every sampled batch;
nothing else in TD3 changes. Prints the buffer's statistics, alpha and the mean return of a
few evaluation episodes (raw rewards: the wrapper-free env).
"""

import argparse

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import TD3
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

from rrs.sb3 import RRSReplayBuffer


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=None, help="save the model and its buffer here")
    args = parser.parse_args()
    torch.set_num_threads(1)  # on small machines one thread is the fastest
    model = TD3(
        "MlpPolicy",
        gym.make("Hopper-v5"),
        learning_starts=min(10_000, args.steps // 2),
        replay_buffer_class=RRSReplayBuffer,
        replay_buffer_kwargs={"alpha": "auto"},  # RRS(auto): window 100k, alpha in [0.5, 1]
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    model.learn(args.steps, progress_bar=False)
    stats = model.replay_buffer.rrs_stats
    print("buffer rewards:", {k: round(v, 4) for k, v in stats.summary().items()}, "alpha", stats.alpha)
    mean, std = evaluate_policy(model, Monitor(gym.make("Hopper-v5")), n_eval_episodes=5)
    print(f"evaluation return after {args.steps} steps: {mean:.1f} +- {std:.1f}")
    if args.out:
        model.save(f"{args.out}/td3")
        model.save_replay_buffer(f"{args.out}/buffer.pkl")
    assert np.isfinite(mean)


if __name__ == "__main__":
    main()
