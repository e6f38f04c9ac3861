"""rrs.ReplayStats: the statistics of the current contents after wrap-around, against NumPy
over an independent ring; shaping of sampled batches against the NumPy reference."""

import numpy as np
import pytest
import reference as ref

import rrs


@pytest.mark.parametrize("dtype", ["float32", "float64", "i16f16", "i32f32"])
@pytest.mark.parametrize("capacity", [1, 7, 128])
def test_statistics_equal_numpys_of_the_contents_after_wraparound(random_rewards, dtype, capacity):
    stats = rrs.ReplayStats(capacity, dtype)
    # The values as the type holds them.
    if dtype == "float32":
        values = random_rewards.astype(np.float32).astype(np.float64)
    elif dtype in ("i16f16", "i32f32"):
        lsb = 2.0 ** (-16 if dtype == "i16f16" else -32)
        values = np.round(random_rewards / lsb) * lsb
    else:
        values = random_rewards
    ring, pushed = np.zeros(capacity), 0  # an independent ring buffer
    for chunk in np.array_split(values, 40):
        stats.push(chunk)
        for r in chunk:
            ring[pushed % capacity] = r
            pushed += 1
        contents = ring[: min(pushed, capacity)]
        s = stats.summary()
        assert s["count"] == len(contents) == len(stats)
        assert s["min"] == contents.min() and s["max"] == contents.max()
        rtol = 1e-6 if dtype == "float32" else 1e-12
        atol = {"i16f16": 2.0**-15, "i32f32": 2.0**-31}.get(dtype, 1e-12)  # 2 LSB
        np.testing.assert_allclose(s["mean"], contents.mean(), rtol=rtol, atol=atol)
        np.testing.assert_allclose(s["std"], contents.std(), rtol=rtol, atol=atol)
        np.testing.assert_array_equal(np.sort(stats.values()), np.sort(contents))
    assert stats.head == len(values) % capacity


@pytest.mark.parametrize("variant", ["rrs", "normalize", "centering", "none"])
@pytest.mark.parametrize("scale", ["max", "max_abs", "std"])
def test_sampled_batches_are_shaped_with_the_statistics_now(hopper_rewards, variant, scale):
    capacity = 300
    stats = rrs.ReplayStats(capacity, "float64", variant=variant, alpha=0.5, scale=scale)
    rng = np.random.default_rng(3)
    for chunk in np.array_split(hopper_rewards, 10):
        stats.push(chunk)
        contents = stats.values()
        batch = rng.choice(contents, 64)
        want = ref.shape(batch, ref.stats(contents), 0.5, scale, 1e-8, variant)
        np.testing.assert_allclose(stats.shape(batch), want, rtol=1e-9, atol=1e-12)
    assert stats.alpha == (0.5 if variant == "rrs" else None)


def test_auto_alpha_steps_once_per_reward(random_rewards):
    stats = rrs.ReplayStats(50, "float64", alpha="auto", alpha_window=20)
    model = ref.Stream(alpha="auto", alpha_window=20, window=50)
    for r in random_rewards:
        model.observe_one(r)
    stats.push(random_rewards)
    np.testing.assert_allclose(stats.alpha, model.alpha, rtol=1e-12)
    assert stats.alpha < 1.0


def test_clear_and_capacity():
    stats = rrs.ReplayStats(4)
    stats.push(np.arange(6, dtype=np.float32))
    assert (len(stats), stats.capacity, stats.head) == (4, 4, 2)
    np.testing.assert_array_equal(stats.values(), [2, 3, 4, 5])
    stats.clear()
    assert len(stats) == 0 and stats.summary() is None and stats == rrs.ReplayStats(4)
