"""Pickling, to_bytes/from_bytes and save/load: bit-identical state, and the restored object
continues exactly as the original; damaged bytes are refused."""

import copy
import pickle

import numpy as np
import pytest

import rrs

MAKERS = [
    lambda: rrs.Shaper("float32", alpha_window=13),
    lambda: rrs.Shaper("float64", alpha=0.5, scale="std", window=17),
    lambda: rrs.Shaper("i16f16", alpha_window=9),
    lambda: rrs.Shaper("i32f32", window=5, scale="max_abs"),
    lambda: rrs.ReplayStats(64, "float32", alpha_window=11),
    lambda: rrs.ReplayStats(10, "float64", variant="normalize"),
    lambda: rrs.ReplayStats(10, "i16f16", alpha=1.0),
]


def feed(obj, rewards):
    if isinstance(obj, rrs.Shaper):
        return obj.step(rewards)
    obj.push(rewards)
    return obj.shape(rewards)


@pytest.mark.parametrize("make", MAKERS)
@pytest.mark.parametrize("how", ["pickle", "bytes", "file", "deepcopy"])
def test_round_trip_is_bit_identical_and_continues(tmp_path, random_rewards, make, how):
    a = make()
    feed(a, random_rewards[:333])
    if how == "pickle":
        b = pickle.loads(pickle.dumps(a))
    elif how == "bytes":
        b = type(a).from_bytes(a.to_bytes())
    elif how == "file":
        a.save(tmp_path / "state.ckpt")
        b = type(a).load(str(tmp_path / "state.ckpt"))
    else:
        b = copy.deepcopy(a)
    assert b is not a and b == a and b.to_bytes() == a.to_bytes()
    for chunk in np.array_split(random_rewards[333:], 5):
        np.testing.assert_array_equal(feed(a, chunk), feed(b, chunk))
    assert b.to_bytes() == a.to_bytes() and b.alpha == a.alpha


def test_damaged_bytes_are_refused(tmp_path):
    s = rrs.Shaper()
    s.observe(np.array([1.0, 2.0]))
    data = bytearray(s.to_bytes())
    data[-1] ^= 0x40
    with pytest.raises(ValueError, match="corrupted"):
        rrs.Shaper.from_bytes(bytes(data))
    with pytest.raises(ValueError, match="truncated"):
        rrs.Shaper.from_bytes(bytes(data[:30]))
    with pytest.raises(ValueError, match="not an rrs checkpoint"):
        rrs.Shaper.from_bytes(b"hello world, not a state")
    with pytest.raises(ValueError):
        rrs.ReplayStats.from_bytes(s.to_bytes())  # another kind of state
    with pytest.raises(OSError):
        rrs.Shaper.load(tmp_path / "missing.ckpt")
