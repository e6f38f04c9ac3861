"""``shape(rewards, out=...)``: results written into a given array (in place when it is the
input, as ``RRSReplayBuffer`` does), against the NumPy reference; an ``out`` that does not fit
raises and is left untouched."""

import numpy as np
import pytest
import reference as ref

import rrs


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("variant", ["rrs", "normalize"])
def test_replay_stats_shape_into_out_and_in_place(hopper_rewards, dtype, variant):
    stats = rrs.ReplayStats(300, "float64", variant=variant, alpha=0.5)
    stats.push(hopper_rewards[:500])
    contents = stats.values()
    batch = np.random.default_rng(5).choice(contents, 256).astype(dtype)
    want = ref.shape(batch.astype(np.float64), ref.stats(contents), 0.5, "max", 1e-8, variant)
    tol = dict(rtol=1e-6, atol=1e-6) if dtype == np.float32 else dict(rtol=1e-9, atol=1e-12)
    out = np.full_like(batch, np.nan)
    got = stats.shape(batch, out=out)
    assert got is out and got.dtype == dtype
    np.testing.assert_allclose(out, want, **tol)
    # In place, through a view (SB3's (batch, 1) rewards reshaped).
    column = batch.reshape(-1, 1).copy()
    flat = column.reshape(-1)
    stats.shape(flat, out=flat)
    np.testing.assert_allclose(column.ravel(), want, **tol)
    np.testing.assert_array_equal(column.ravel(), out)


def test_shaper_shape_into_out(random_rewards):
    s = rrs.Shaper("float64", alpha=1.0, window=50)
    model = ref.Stream(alpha=1.0, window=50)
    s.observe(random_rewards)
    for r in random_rewards:
        model.observe_one(r)
    batch = random_rewards[:40].copy()
    want = model.shape(batch)
    s.shape(batch, out=batch)
    np.testing.assert_allclose(batch, want, rtol=1e-9, atol=1e-12)


BAD_OUT = [
    (np.zeros(4, np.float64), TypeError, "dtype of rewards"),
    (np.zeros(3, np.float32), ValueError, "3 elements, rewards 4"),
    (np.zeros((4, 1), np.float32), ValueError, "1-D"),
    ([0.0] * 4, TypeError, "numpy.ndarray"),
]


@pytest.mark.parametrize("bad,error,message", BAD_OUT)
def test_bad_out_raises_and_is_untouched(bad, error, message):
    stats = rrs.ReplayStats(10, "float32", alpha=1.0)
    stats.push(np.array([1.0, 2.0, 5.0], np.float32))
    before = stats.to_bytes()
    snapshot = np.array(bad, copy=True)
    with pytest.raises(error, match=message):
        stats.shape(np.ones(4, np.float32), out=bad)
    np.testing.assert_array_equal(np.asarray(bad), snapshot)
    assert stats.to_bytes() == before


def test_read_only_out_is_refused():
    stats = rrs.ReplayStats(10, "float32", alpha=1.0)
    stats.push(np.array([1.0, 2.0], np.float32))
    out = np.zeros(2, np.float32)
    out.flags.writeable = False
    with pytest.raises(ValueError, match="not writeable"):
        stats.shape(np.ones(2, np.float32), out=out)
    assert not out.any()


@pytest.mark.parametrize("n", [1, 256, 4096, 5000])
@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_in_place_equals_a_new_array_at_every_length(n, dtype):
    """Up to 4,096 rewards of the statistics' own type are shaped in the array's memory, longer
    ones (and other types) through a copy: the same values either way, and the reference's."""
    rng = np.random.default_rng(n)
    rewards = rng.normal(1.0, 2.0, 10_000)
    stats = rrs.ReplayStats(10_000, dtype, alpha=0.5)
    stats.push(rewards)
    batch = rng.choice(rewards, n).astype(dtype)
    fresh = stats.shape(batch)
    stats.shape(batch, out=batch)
    np.testing.assert_array_equal(batch, fresh)
    contents = stats.values().astype(np.float64)
    raw = rng.choice(rewards, n).astype(dtype)
    want = ref.shape(raw.astype(np.float64), ref.stats(contents), 0.5)
    got = raw.copy()
    stats.shape(got, out=got)
    tol = dict(rtol=1e-6, atol=1e-6) if dtype == "float32" else dict(rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(got, want, **tol)


def test_in_place_refusals_leave_the_array_untouched():
    stats = rrs.ReplayStats(10, "float32", alpha=1.0)
    stats.push(np.array([1.0, 2.0], np.float32))
    x = np.array([1.0, np.nan, 3.0], np.float32)
    with pytest.raises(ValueError, match="NaN or infinite"):
        stats.shape(x, out=x)
    np.testing.assert_array_equal(x, np.array([1.0, np.nan, 3.0], np.float32))
    y = np.array([1.0, 2.0], np.float32)
    y.flags.writeable = False
    with pytest.raises(ValueError, match="not writeable"):
        stats.shape(y, out=y)
    np.testing.assert_array_equal(y, [1.0, 2.0])
    # Fixed point: in place through a copy, the same values as a new array.
    q = rrs.ReplayStats(10, "i16f16", alpha=1.0)
    q.push(np.array([1.0, 2.0, 4.0]))
    z = np.array([0.5, 3.0])
    fresh = q.shape(z)
    q.shape(z, out=z)
    np.testing.assert_array_equal(z, fresh)
