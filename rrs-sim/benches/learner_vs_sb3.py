#!/usr/bin/env python3
"""Learning-phase throughput of rrs-sim's TD3 and SAC against Stable-Baselines3, side by side.

Both learners run Hopper-v5 single-threaded with the same hyperparameters (batch 256, 256-256
networks, Adam 3e-4, tau 0.005, gamma 0.99, one gradient step per environment step). Each does
START random steps, then STEPS learning steps; the figure is environment steps per second of the
learning phase (evaluation excluded).

    python3 rrs-sim/benches/learner_vs_sb3.py                 # rrs-sim only (+ SB3 if installed)
    python3 rrs-sim/benches/learner_vs_sb3.py --install-sb3   # first make build/sb3-venv

`--install-sb3` makes a separate venv, build/sb3-venv, with stable-baselines3 2.9.0, gymnasium
1.4.0 with its MuJoCo extra (imageio) and mujoco 3.17.0. Only PyPI is reachable here, whose torch
is the CUDA build (5.5 GB installed; about 3 minutes here);
with a CPU wheel index reachable, pass `--torch-index URL`. Nothing is installed without the flag.
"""
import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SB3_VENV = ROOT / "build" / "sb3-venv"
SB3_PY = SB3_VENV / "bin" / "python"

SB3_RUN = r"""
import sys, time
import torch, gymnasium as gym
from stable_baselines3 import TD3, SAC
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import NormalActionNoise
import numpy as np
torch.set_num_threads(1)
algo, start, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
env = gym.make("Hopper-v5")
class Clock(BaseCallback):
    def __init__(self):
        super().__init__(); self.t0 = None
    def _on_step(self):
        if self.num_timesteps == start + 1:
            self.t0 = time.perf_counter()
        return True
kw = dict(learning_starts=start, batch_size=256, learning_rate=3e-4, tau=0.005, gamma=0.99,
          train_freq=1, gradient_steps=1, policy_kwargs=dict(net_arch=[256, 256]), seed=0,
          device="cpu", verbose=0)
if algo == "td3":
    noise = NormalActionNoise(np.zeros(3), 0.1 * np.ones(3))
    model = TD3("MlpPolicy", env, action_noise=noise, policy_delay=2, target_policy_noise=0.2,
                target_noise_clip=0.5, **kw)
else:
    model = SAC("MlpPolicy", env, ent_coef="auto", **kw)
cb = Clock()
model.learn(total_timesteps=start + steps, callback=cb)
print((steps - 1) / (time.perf_counter() - cb.t0))
"""


def rrs(binary, algo, start, steps, out):
    run_dir = out / f"rrs-{algo}"
    subprocess.run(["rm", "-rf", str(run_dir)], check=True)
    subprocess.run(
        [str(binary), "train", "--task", "hopper", "--algo", algo, "--seed", "0",
         "--steps", str(start + steps), "--start-steps", str(start),
         "--eval-every", str(10 * (start + steps)), "--eval-episodes", "1",
         "--checkpoint-every", str(10 * (start + steps)), "--out", str(run_dir), "--quiet"],
        check=True)
    summary = (run_dir / "summary.toml").read_text()
    return float(next(l.split("=")[1] for l in summary.splitlines()
                      if l.startswith("learn_steps_per_s")))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--start", type=int, default=2000, help="random steps before learning")
    ap.add_argument("--steps", type=int, default=3000, help="learning steps timed")
    ap.add_argument("--install-sb3", action="store_true", help="make build/sb3-venv first")
    ap.add_argument("--torch-index", help="pip index URL of CPU torch wheels")
    args = ap.parse_args()

    if args.install_sb3 and not SB3_PY.exists():
        subprocess.run([sys.executable, "-m", "venv", str(SB3_VENV)], check=True)
        pip = [str(SB3_PY), "-m", "pip", "install", "-q"]
        if args.torch_index:
            subprocess.run(pip + ["--index-url", args.torch_index, "torch"], check=True)
        subprocess.run(pip + ["stable-baselines3==2.9.0", "gymnasium[mujoco]==1.4.0", "mujoco==3.17.0"], check=True)

    env = dict(os.environ, CARGO_TARGET_DIR=os.environ.get("CARGO_TARGET_DIR", str(ROOT / "target")))
    subprocess.run(["cargo", "build", "-q", "--release", "-p", "rrs-sim"], cwd=ROOT, check=True, env=env)
    binary = Path(env["CARGO_TARGET_DIR"]) / "release" / "rrs-sim"
    out = ROOT / "build" / "learner-vs-sb3"
    out.mkdir(parents=True, exist_ok=True)

    print(f"Hopper-v5, {args.start} random steps, then {args.steps} learning steps timed; "
          "env steps/s of the learning phase, one thread")
    print("| algo | rrs-sim | Stable-Baselines3 2.9 | ratio |")
    print("|---|---|---|---|")
    for algo in ["td3", "sac"]:
        ours = rrs(binary, algo, args.start, args.steps, out)
        if SB3_PY.exists():
            r = subprocess.run([str(SB3_PY), "-c", SB3_RUN, algo, str(args.start), str(args.steps)],
                               check=True, capture_output=True, text=True,
                               env=dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1"))
            theirs = float(r.stdout.strip().splitlines()[-1])
            print(f"| {algo} | {ours:.0f} | {theirs:.0f} | {ours / theirs:.2f}x |")
        else:
            print(f"| {algo} | {ours:.0f} | not installed (--install-sb3) | |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
