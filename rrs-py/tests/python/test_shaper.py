"""rrs.Shaper against the NumPy reference: every type, activation, scale, alpha rule and
statistics kind, on random and recorded (Hopper-v5) reward streams."""

import itertools

import numpy as np
import pytest
import reference as ref

import rrs

# Tolerances (absolute, relative) per type and activation, from rrs-core's documented errors:
# float64 exact agrees to round-off; the rational activation within its fit (1.1e-7 absolute
# in f64 and I32F32, 9.5e-7 in f32, 2 LSB in I16F16, divided by alpha >= 0.5); float32 adds
# its rounding of the statistics and of x; fixed point its rounding of x to one LSB (the
# reference is given the statistics rounded to the type, as the type holds them).
TOLERANCE = {
    ("float64", "exact"): (1e-11, 1e-9),
    ("float64", "rational"): (5e-7, 5e-6),
    ("float32", "exact"): (2e-5, 1e-4),
    ("float32", "rational"): (2e-5, 1e-4),
    ("i32f32", "rational"): (2e-5, 2e-3),
    ("i16f16", "rational"): (3e-4, 2e-3),
}
LSB = {"i16f16": 2.0**-16, "i32f32": 2.0**-32}


def quantize(values, dtype):
    """The rewards as the shaper's type holds them (what the reference must be given)."""
    v = np.asarray(values, dtype=np.float64)
    if dtype == "float32":
        return v.astype(np.float32).astype(np.float64)
    if dtype in LSB:
        return np.round(v / LSB[dtype]) * LSB[dtype]
    return v


CASES = [
    (dtype, activation, scale, alpha, window)
    for (dtype, activation), scale, alpha, window in itertools.product(
        TOLERANCE, ["max", "max_abs", "std"], [0.5, 1.0, "auto"], [None, 50]
    )
]


@pytest.mark.parametrize("stream", ["random_rewards", "hopper_rewards"])
@pytest.mark.parametrize("dtype,activation,scale,alpha,window", CASES)
def test_step_and_shape_match_numpy(request, stream, dtype, activation, scale, alpha, window):
    rewards = request.getfixturevalue(stream)
    options = dict(alpha=alpha, alpha_window=25, scale=scale, window=window)
    shaper = rrs.Shaper(dtype, activation=activation, **options)
    lsb = LSB.get(dtype)
    model = ref.Stream(**options, q=None if lsb is None else lambda x: np.round(x / lsb) * lsb)
    atol, rtol = TOLERANCE[(dtype, activation)]
    q = quantize(rewards, dtype)
    for chunk in np.array_split(q, 7):
        got = shaper.step(chunk)
        want = model.step(chunk)
        np.testing.assert_allclose(got, want, atol=atol, rtol=rtol)
        np.testing.assert_allclose(shaper.alpha, model.alpha, atol=atol, rtol=rtol)
        probe = np.linspace(q.min() - 1.0, q.max() + 1.0, 33)
        probe = quantize(probe, dtype)
        np.testing.assert_allclose(shaper.shape(probe), model.shape(probe), atol=atol, rtol=rtol)
    s, m = shaper.summary(), ref.stats(model.contents())
    assert s["count"] == m["count"] == (len(q) if window is None else window)
    assert s["min"] == m["min"] and s["max"] == m["max"]
    np.testing.assert_allclose([s["mean"], s["std"]], [m["mean"], m["std"]], rtol=1e-5, atol=LSB.get(dtype, 0.0) * 2)
    if alpha == "auto":
        assert 0.75 <= shaper.alpha <= 1.0 and shaper.alpha != 1.0, "the rule moved alpha"


@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_output_dtype_follows_input(dtype):
    shaper = rrs.Shaper("float64", alpha=1.0)
    out = shaper.step(np.array([1.0, 2.0, 3.0], dtype=dtype))
    assert out.dtype == np.dtype(dtype) and out.shape == (3,)


def test_shape_changes_nothing_and_observe_then_shape_is_step(random_rewards):
    a, b = rrs.Shaper("float64"), rrs.Shaper("float64")
    before = a.step(random_rewards[:10]).copy()
    bytes_before = a.to_bytes()
    a.shape(random_rewards)
    assert a.to_bytes() == bytes_before
    b.observe(random_rewards[:10])
    # observe then shape uses the final statistics for all; step shapes each with its own.
    np.testing.assert_array_equal(b.shape(random_rewards[9:10]), before[9:10])
    assert a == b


def test_defaults_are_the_papers():
    s = rrs.Shaper()
    assert (s.dtype, s.alpha, s.window, s.count) == ("float32", 1.0, None, 0)
    assert "alpha_window=100000" in repr(s) and "scale='max'" in repr(s)
    assert rrs.Shaper("i16f16").summary() is None
    assert "activation='rational'" in repr(rrs.Shaper("i16f16"))


def test_reset_forgets(random_rewards):
    s = rrs.Shaper("float64", alpha_window=5)
    s.observe(random_rewards)
    s.reset()
    assert s.count == 0 and s.alpha == 1.0 and s == rrs.Shaper("float64", alpha_window=5)
