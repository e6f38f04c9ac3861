"""The Gymnasium wrappers inside real Hopper-v5 loops (single and vector envs): the rewards
they return equal the NumPy reference's stream shaping of the raw rewards, which an inner
recorder wrapper captures; freezing, pickling and the vector version."""

import pickle

import numpy as np
import pytest
import reference as ref

gym = pytest.importorskip("gymnasium")

import rrs  # noqa: E402
from rrs.wrappers import RRSReward, RRSRewardVector  # noqa: E402


class Recorder(gym.Wrapper):
    """Keeps the raw rewards of the env it wraps."""

    def __init__(self, env):
        super().__init__(env)
        self.rewards = []

    def step(self, action):
        out = self.env.step(action)
        self.rewards.append(float(out[1]))
        return out


def run(env, steps, seed):
    env.action_space.seed(seed)
    env.reset(seed=seed)
    out = []
    for _ in range(steps):
        _, r, terminated, truncated, _ = env.step(env.action_space.sample())
        out.append(r)
        if terminated or truncated:
            env.reset()
    return np.array(out)


@pytest.mark.parametrize("options", [dict(alpha=1.0), dict(alpha_window=40, scale="std"), dict(window=64, alpha=0.5)])
def test_wrapper_in_a_hopper_loop_matches_numpy(options):
    recorder = Recorder(gym.make("Hopper-v5"))
    env = RRSReward(recorder, **options)
    shaped = run(env, 400, seed=1)
    want = ref.Stream(**options).step(recorder.rewards)
    np.testing.assert_allclose(shaped, want, rtol=1e-9, atol=1e-12)
    assert env.shaper.count == (400 if "window" not in options else 64)
    assert all(isinstance(r, float) for r in shaped[:3])


def test_frozen_statistics_shape_without_observing():
    recorder = Recorder(gym.make("Hopper-v5"))
    env = RRSReward(recorder, alpha=1.0)
    run(env, 100, seed=2)
    state = env.shaper.to_bytes()
    env.update_running_stats = False
    frozen = run(env, 50, seed=3)
    assert env.shaper.to_bytes() == state
    model = ref.Stream(alpha=1.0)
    for r in recorder.rewards[:100]:
        model.observe_one(r)
    np.testing.assert_allclose(frozen, model.shape(recorder.rewards[100:]), rtol=1e-9, atol=1e-12)


def test_wrapper_pickles_with_its_state():
    env = RRSReward(gym.make("Hopper-v5"), alpha_window=10)
    run(env, 30, seed=4)
    shaper = pickle.loads(pickle.dumps(env.shaper))
    assert shaper == env.shaper
    x = np.array([0.5, 1.5])
    np.testing.assert_array_equal(shaper.step(x), env.shaper.step(x.copy()))


def test_vector_wrapper_in_a_hopper_loop_matches_numpy():
    n = 3
    envs = gym.vector.SyncVectorEnv([lambda: gym.make("Hopper-v5") for _ in range(n)])
    raw = []

    class RecorderVec(gym.vector.VectorWrapper):
        def step(self, actions):
            out = self.env.step(actions)
            raw.append(np.array(out[1], dtype=np.float64))
            return out

    env = RRSRewardVector(RecorderVec(envs), alpha_window=25)
    env.action_space.seed(5)
    env.reset(seed=5)
    shaped = []
    for _ in range(150):
        _, r, _, _, _ = env.step(env.action_space.sample())
        assert r.shape == (n,) and r.dtype == np.float64
        shaped.append(r)
    model = ref.Stream(alpha_window=25)
    want = model.step(np.concatenate(raw))  # sub-environment order within each step
    np.testing.assert_allclose(np.concatenate(shaped), want, rtol=1e-9, atol=1e-12)
    assert env.shaper.count == 150 * n
    assert env.shaper.alpha == pytest.approx(model.alpha, rel=1e-12) and env.shaper.alpha < 1.0
    env.update_running_stats = False
    before = env.shaper.to_bytes()
    env.step(env.action_space.sample())
    assert env.shaper.to_bytes() == before
    envs.close()


def test_wrapper_options_are_checked():
    with pytest.raises(ValueError, match="scale must be"):
        RRSReward(gym.make("Hopper-v5"), scale="median")
    with pytest.raises(TypeError):
        RRSReward(gym.make("Hopper-v5"), gamma=0.99)
    assert isinstance(RRSReward(gym.make("Hopper-v5")).shaper, rrs.Shaper)
