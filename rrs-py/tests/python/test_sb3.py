"""RRSReplayBuffer inside a real SB3 TD3 on Hopper-v5 (3,000 steps, the ring wraps), built
by hand as CleanRL does, and with bad input. The sampled rewards equal rrs-std's shaping of
the buffer's raw rewards, and the NumPy reference's, with the statistics of the buffer's
contents; save, load and continue.

Needs torch and stable-baselines3 (scripts/setup installs them into the test venv). With
RRS_REQUIRE_SB3=1 (scripts/test sets it) a missing SB3 fails the run instead of skipping."""

import os
from unittest import mock

import numpy as np
import pytest
import reference as ref

gym = pytest.importorskip("gymnasium")
if os.environ.get("RRS_REQUIRE_SB3") == "1":
    import stable_baselines3 as sb3  # noqa: F401  (must be there: fail loudly)
else:
    sb3 = pytest.importorskip("stable_baselines3")

import torch  # noqa: E402
from stable_baselines3 import TD3  # noqa: E402
from stable_baselines3.common.buffers import ReplayBuffer  # noqa: E402

from rrs.sb3 import RRSReplayBuffer  # noqa: E402

F32_TOL = dict(rtol=1e-4, atol=2e-5)
# One thread: on 2 cores torch's default pool made each TD3 step 25x slower.
torch.set_num_threads(1)


class Recorder(gym.Wrapper):
    """Keeps the raw rewards, as float32 (what the buffer stores)."""

    def __init__(self, env):
        super().__init__(env)
        self.rewards = []

    def step(self, action):
        out = self.env.step(action)
        self.rewards.append(np.float32(out[1]))
        return out


def check_samples(buf, seed, alpha):
    """RRSReplayBuffer's samples against SB3's own ``ReplayBuffer._get_samples`` on the same
    buffer and random draws: every field equal bit for bit but the rewards, which equal
    rrs-std's shaping of SB3's raw rewards (bit for bit) and the NumPy reference's; the same
    through the fallback (int32 indices: SB3's gather, then the reward hook)."""
    rng = np.random.default_rng(seed)
    inds = rng.integers(0, buf.buffer_size if buf.full else buf.pos, 256)
    np.random.seed(seed)
    with mock.patch.object(buf, "_normalize_reward", lambda r, env=None: r):
        sb3_samples = ReplayBuffer._get_samples(buf, inds)  # SB3's own code, unshaped
    np.random.seed(seed)
    ours = buf._get_samples(inds)
    np.random.seed(seed)
    fallback = buf._get_samples(inds.astype(np.int32))
    for name in ("observations", "actions", "next_observations", "dones"):
        assert torch.equal(getattr(ours, name), getattr(sb3_samples, name)), name
        assert torch.equal(getattr(fallback, name), getattr(sb3_samples, name)), name
    assert ours.rewards.shape == sb3_samples.rewards.shape == (256, 1)
    assert ours.rewards.dtype == sb3_samples.rewards.dtype == torch.float32
    assert torch.equal(fallback.rewards, ours.rewards)
    raw = sb3_samples.rewards.numpy().ravel()
    shaped = ours.rewards.numpy().ravel()
    np.testing.assert_array_equal(shaped, buf.rrs_stats.shape(raw))
    contents = buf.rewards[: buf.buffer_size if buf.full else buf.pos].ravel()
    want = ref.shape(raw, ref.stats(contents), alpha)
    np.testing.assert_allclose(shaped, want, **F32_TOL)
    assert (shaped > 0).all() and not np.allclose(shaped, raw)


def check_stats(buf):
    contents = buf.rewards[: buf.buffer_size if buf.full else buf.pos].ravel().astype(np.float64)
    s = buf.rrs_stats.summary()
    assert s["count"] == contents.size and s["min"] == contents.min() and s["max"] == contents.max()
    np.testing.assert_allclose([s["mean"], s["std"]], [contents.mean(), contents.std()], rtol=1e-6)
    np.testing.assert_array_equal(np.sort(buf.rrs_stats.values()), np.sort(contents.astype(np.float32)))


def test_td3_on_hopper_save_load_continue(tmp_path):
    env = Recorder(gym.make("Hopper-v5"))
    kwargs = dict(alpha_window=500)
    model = TD3(
        "MlpPolicy",
        env,
        buffer_size=2000,  # 3,000 steps: the ring wraps and evicts
        learning_starts=500,
        batch_size=64,
        policy_kwargs=dict(net_arch=[64, 64]),
        replay_buffer_class=RRSReplayBuffer,
        replay_buffer_kwargs=kwargs,
        seed=0,
        device="cpu",
    )
    model.learn(3000)
    buf = model.replay_buffer
    assert isinstance(buf, RRSReplayBuffer) and buf.full and len(env.rewards) == 3000
    check_stats(buf)
    stream = ref.Stream(alpha_window=500, window=2000)
    for r in env.rewards:
        stream.observe_one(r)
    np.testing.assert_allclose(buf.rrs_stats.alpha, stream.alpha, rtol=1e-5)
    assert buf.rrs_stats.alpha < 1.0
    check_samples(buf, 11, buf.rrs_stats.alpha)

    model.save(tmp_path / "td3.zip")
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    env2 = Recorder(gym.make("Hopper-v5"))
    loaded = TD3.load(tmp_path / "td3.zip", env=env2, device="cpu")
    loaded.load_replay_buffer(tmp_path / "buffer.pkl")
    buf2 = loaded.replay_buffer
    assert isinstance(buf2, RRSReplayBuffer)
    assert buf2.rrs_stats == buf.rrs_stats and buf2.rrs_stats.to_bytes() == buf.rrs_stats.to_bytes()
    loaded.learn(300, reset_num_timesteps=False)
    check_stats(buf2)
    for r in env2.rewards:
        stream.observe_one(r)
    np.testing.assert_allclose(buf2.rrs_stats.alpha, stream.alpha, rtol=1e-5)
    check_samples(buf2, 12, buf2.rrs_stats.alpha)


def test_cleanrl_style_buffer_with_two_envs_wraps():
    obs_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
    act_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    buf = RRSReplayBuffer(
        1000, obs_space, act_space, "cpu", n_envs=2, handle_timeout_termination=False, alpha=1.0
    )
    assert buf.rrs_stats.capacity == 1000
    rng = np.random.default_rng(0)
    for t in range(700):
        obs = rng.normal(size=(2, 3)).astype(np.float32)
        reward = rng.normal(3.0, 2.0, size=2)
        buf.add(obs, obs, rng.normal(size=(2, 2)), reward, np.array([t % 50 == 0] * 2), [{}, {}])
    assert buf.full and buf.pos == 200
    check_stats(buf)
    check_samples(buf, 3, 1.0)
    samples = buf.sample(32)
    assert samples.rewards.shape == (32, 1)


def test_memory_optimized_buffer_wraps():
    """optimize_memory_usage=True: SB3 reads next observations from the next row."""
    space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    buf = RRSReplayBuffer(
        300, space, space, "cpu", optimize_memory_usage=True, handle_timeout_termination=False,
        alpha=0.5,
    )
    rng = np.random.default_rng(4)
    for _ in range(450):
        obs = rng.normal(size=(1, 2)).astype(np.float32)
        buf.add(obs, obs, rng.normal(size=(1, 2)), rng.normal(1.0, 2.0, 1), np.array([False]),
                [{}])
    assert buf.full and buf.optimize_memory_usage
    check_stats(buf)
    check_samples(buf, 5, 0.5)


def test_bad_reward_is_refused_before_storing():
    space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    buf = RRSReplayBuffer(10, space, space, "cpu")
    o = np.zeros((1, 1), np.float32)
    buf.add(o, o, o, np.array([1.0]), np.array([False]), [{}])
    with pytest.raises(ValueError, match="NaN or infinite"):
        buf.add(o, o, o, np.array([np.nan]), np.array([False]), [{}])
    assert buf.pos == 1 and len(buf.rrs_stats) == 1
    with pytest.raises(ValueError, match="scale must be"):
        RRSReplayBuffer(10, space, space, "cpu", scale="median")


def test_reward_normalizing_vecnormalize_is_refused():
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    buf = RRSReplayBuffer(10, space, space, "cpu")
    o = np.zeros((1, 1), np.float32)
    buf.add(o, o, o, np.array([1.0]), np.array([False]), [{}])
    venv = VecNormalize(DummyVecEnv([lambda: gym.make("Pendulum-v1")]), norm_reward=True)
    with pytest.raises(ValueError, match="norm_reward=False"):
        buf.sample(4, env=venv)


def test_every_reward_form_is_stored_as_sb3_stores_it():
    """float32 and float64 arrays go to the statistics as they are, other forms converted
    first: either way the statistics hold exactly the float32 values SB3's array holds."""
    space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    buf = RRSReplayBuffer(20, space, space, "cpu", n_envs=2, alpha=1.0)
    o = np.zeros((2, 1), np.float32)
    forms = [
        np.array([0.1, -1e-9]),  # float64: rounded to float32
        np.array([0.1, 2.5], np.float32),
        [0.3, 0.7],  # a list
        np.array([3, -4]),  # integers
        np.array([1e-45, 16777217.0]),  # float64 below float32's subnormals, above 2^24
    ]
    for reward in forms:
        buf.add(o, o, o[:, :1], reward, np.array([False, False]), [{}, {}])
    stored = buf.rewards[: buf.pos].ravel()
    np.testing.assert_array_equal(buf.rrs_stats.values(), stored)
    assert buf.rrs_stats.values().dtype == np.float32 and len(stored) == 10
