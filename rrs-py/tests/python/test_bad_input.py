"""Bad input: NaN, inf, out of range, wrong dtype, wrong shape, empty arrays, bad options.
Each raises a clear exception and leaves the state exactly as it was."""

import numpy as np
import pytest

import rrs


def objects():
    """A primed Shaper (running and windowed, float and fixed) and ReplayStats."""
    out = []
    for make in (
        lambda: rrs.Shaper("float32"),
        lambda: rrs.Shaper("float64", window=3),
        lambda: rrs.Shaper("i16f16", alpha=1.0),
        lambda: rrs.ReplayStats(3, "float32"),
        lambda: rrs.ReplayStats(3, "i32f32"),
    ):
        obj = make()
        (obj.observe if isinstance(obj, rrs.Shaper) else obj.push)(np.array([1.0, 2.0, 5.0]))
        out.append(obj)
    return out


def mutators(obj):
    if isinstance(obj, rrs.Shaper):
        return [obj.observe, obj.step, obj.shape]
    return [obj.push, obj.shape]


BAD_VALUES = [
    (np.array([1.0, np.nan]), ValueError, "NaN or infinite"),
    (np.array([np.inf], dtype=np.float32), ValueError, "NaN or infinite"),
    (np.array([2.0, -np.inf]), ValueError, "NaN or infinite"),
    (np.array([], dtype=np.float64), ValueError, "empty"),
    (np.ones((2, 2)), ValueError, "1-D"),
    (np.array(1.0), ValueError, "1-D"),
    (np.float64(1.0), TypeError, "numpy.ndarray"),
    (np.array([1, 2], dtype=np.int64), TypeError, "float32 or float64"),
    (np.array([1.0], dtype=np.float16), TypeError, "float32 or float64"),
    ([1.0, 2.0], TypeError, "numpy.ndarray"),
    (1.0, TypeError, "numpy.ndarray"),
]


@pytest.mark.parametrize("index", range(5))
@pytest.mark.parametrize("bad,error,message", BAD_VALUES)
def test_bad_rewards_raise_and_change_nothing(index, bad, error, message):
    obj = objects()[index]
    for method in mutators(obj):
        before = obj.to_bytes()
        with pytest.raises(error, match=message):
            method(bad)
        assert obj.to_bytes() == before, method


def test_out_of_range():
    s = rrs.Shaper("float32")
    s.observe(np.array([1.0]))
    before = s.to_bytes()
    # Beyond float32, and sums that would overflow: refused whole, the good rewards too.
    with pytest.raises(ValueError, match="outside the range of f32"):
        s.observe(np.array([1.0, 1e39]))
    with pytest.raises(ValueError, match="too large"):
        s.step(np.array([2.0, 3e38, 3e38], dtype=np.float32))
    assert s.to_bytes() == before
    q = rrs.Shaper("i16f16")
    with pytest.raises(ValueError, match="outside the range of I16F16"):
        q.observe(np.array([40000.0]))
    assert q.count == 0
    w = rrs.ReplayStats(4, "float64")
    with pytest.raises(ValueError, match="too large"):
        w.push(np.array([1.0, 1e200]))
    assert len(w) == 0


def test_shape_before_any_reward():
    for obj in (rrs.Shaper(), rrs.ReplayStats(5)):
        with pytest.raises(ValueError, match="no reward statistics yet"):
            obj.shape(np.array([1.0]))


@pytest.mark.parametrize(
    "kwargs,error,message",
    [
        (dict(dtype="int8"), ValueError, "dtype must be"),
        (dict(alpha=0.0), ValueError, "alpha must be finite and > 0"),
        (dict(alpha=float("nan")), ValueError, "alpha must be finite and > 0"),
        (dict(alpha="fast"), ValueError, "'auto' or a positive number"),
        (dict(alpha=[1.0]), TypeError, "'auto' or a positive number"),
        (dict(alpha_min=2.0, alpha_max=1.0), ValueError, "alpha_min must not exceed alpha_max"),
        (dict(alpha_window=0), ValueError, "window must be at least 1"),
        (dict(scale="mean"), ValueError, "scale must be"),
        (dict(eps=0.0), ValueError, "eps must be finite and > 0"),
        (dict(activation="tanh"), ValueError, "activation must be"),
        (dict(dtype="i16f16", activation="exact"), ValueError, "exact activation needs f32 or f64"),
    ],
)
def test_bad_options(kwargs, error, message):
    with pytest.raises(error, match=message):
        rrs.Shaper(**kwargs)
    kwargs = {k: v for k, v in kwargs.items() if k != "dtype"} | (
        {"dtype": kwargs["dtype"]} if "dtype" in kwargs else {}
    )
    with pytest.raises(error, match=message):
        rrs.ReplayStats(10, **kwargs)


def test_bad_sizes():
    with pytest.raises(ValueError, match="window must be between 1"):
        rrs.Shaper(window=0)
    with pytest.raises(ValueError, match="invalid capacity 0"):
        rrs.ReplayStats(0)
    with pytest.raises(ValueError, match="variant must be"):
        rrs.ReplayStats(3, variant="clip")
    with pytest.raises(OverflowError):
        rrs.ReplayStats(-1)
