"""``ReplayStats.shape_at(rewards, rows, cols)``: a replay buffer's reward array read at a
minibatch's indices and shaped in one call (what ``RRSReplayBuffer._get_samples`` uses),
against the NumPy reference over NumPy's own gather ``rewards[rows, cols]``, and bit for bit
against ``shape`` of that gather; bad input refused with nothing changed."""

import numpy as np
import pytest
import reference as ref

import rrs

TOL = {np.float32: dict(rtol=1e-5, atol=1e-6), np.float64: dict(rtol=1e-9, atol=1e-12)}


def buffer(hopper_rewards, size, n_envs, dtype, **options):
    """A full `(size, n_envs)` reward array and the statistics of its contents."""
    values = np.resize(hopper_rewards, size * n_envs).astype(dtype)
    rewards = values.reshape(size, n_envs)
    stats = rrs.ReplayStats(size * n_envs, "float32" if dtype == np.float32 else "float64",
                            **options)
    stats.push(rewards.ravel())  # in the order SB3 stores them
    return rewards, stats


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("n_envs", [1, 3])
@pytest.mark.parametrize("variant,activation", [("rrs", "exact"), ("rrs", "rational"),
                                                ("normalize", None), ("centering", None)])
@pytest.mark.parametrize("n", [1, 256, 5000])  # 5,000: shaped with the GIL released
def test_equals_the_reference_of_numpys_gather(hopper_rewards, dtype, n_envs, variant,
                                               activation, n):
    rewards, stats = buffer(hopper_rewards, 400, n_envs, dtype, variant=variant, alpha=0.5,
                            activation=activation)
    rng = np.random.default_rng(n + n_envs)
    rows = rng.integers(-400, 400, n)  # negative ones count from the end, as in NumPy
    cols = rng.integers(0, n_envs, n)
    before = rewards.copy()
    got = stats.shape_at(rewards, rows, cols)
    assert got.shape == (n, 1) and got.dtype == dtype and got.flags.c_contiguous
    gathered = rewards[rows, cols]
    np.testing.assert_array_equal(got.ravel(), stats.shape(gathered))
    want = ref.shape(gathered, ref.stats(rewards.ravel()), 0.5, "max", 1e-8, variant)
    tol = dict(TOL[dtype])
    if activation == "rational":  # the rational activation approximates the exact one
        tol = dict(rtol=2e-3, atol=1e-4)
    np.testing.assert_allclose(got.ravel(), want, **tol)
    np.testing.assert_array_equal(rewards, before)


def test_strided_arrays_and_indices(hopper_rewards):
    """Not contiguous (a column slice, Fortran order, strided indices): read as NumPy does."""
    wide, stats = buffer(hopper_rewards, 300, 4, np.float32, alpha=1.0)
    rng = np.random.default_rng(1)
    rows, cols = rng.integers(0, 300, 200)[::2], rng.integers(0, 2, 200)[::2]
    for rewards in (wide[:, ::2], np.asfortranarray(wide)):
        assert not rewards.flags.c_contiguous
        got = stats.shape_at(rewards, rows, cols)
        np.testing.assert_array_equal(got.ravel(), stats.shape(rewards[rows, cols]))


BAD = [
    # (rewards, rows, cols, error, message)
    ("f32", [0, 300], [0, 0], IndexError, "index 300 is out of bounds for axis 0 with size 300"),
    ("f32", [-301], [0], IndexError, "index -301 is out of bounds for axis 0 with size 300"),
    ("f32", [0], [2], IndexError, "index 2 is out of bounds for axis 1 with size 2"),
    ("f32", np.array([0], np.int32), [0], TypeError, "rows must be a 1-D int64"),
    ("f32", [[0]], [0], TypeError, "rows must be a 1-D int64"),
    ("f32", [0], np.array([0.0]), TypeError, "cols must be a 1-D int64"),
    ("f64", [0], [0], TypeError, "rewards must be a 2-D numpy.ndarray of the statistics' dtype"),
    ("1-D", [0], [0], TypeError, "rewards must be a 2-D"),
    ("f32", [0, 1], [0], ValueError, "rows has 2 indices, cols 1"),
    ("f32", [], [], ValueError, "rows and cols are empty"),
    ("nan", [0, 5], [1, 1], ValueError, "NaN or infinite"),
]


@pytest.mark.parametrize("kind,rows,cols,error,message", BAD)
def test_bad_input_is_refused_and_changes_nothing(hopper_rewards, kind, rows, cols, error,
                                                  message):
    rewards, stats = buffer(hopper_rewards, 300, 2, np.float32, alpha=1.0)
    arrays = {"f32": rewards, "f64": rewards.astype(np.float64), "1-D": rewards.ravel(),
              "nan": rewards.copy()}
    arrays["nan"][5, 1] = np.nan  # in the array, not in the statistics
    as_array = lambda x: x if isinstance(x, np.ndarray) else np.array(x, np.int64)  # noqa: E731
    rows, cols = as_array(rows), as_array(cols)
    before = stats.to_bytes()
    with pytest.raises(error, match=message):
        stats.shape_at(arrays[kind], rows, cols)
    assert stats.to_bytes() == before


def test_a_list_of_indices_and_other_statistics_are_refused(hopper_rewards):
    rewards, stats = buffer(hopper_rewards, 300, 1, np.float32, alpha=1.0)
    with pytest.raises(TypeError, match="rows must be a 1-D int64"):
        stats.shape_at(rewards, [0, 1], np.zeros(2, np.int64))
    fixed = rrs.ReplayStats(10, "i16f16", alpha=1.0)
    fixed.push(np.ones(3))
    with pytest.raises(TypeError, match="float32 or float64 statistics, not i16f16"):
        fixed.shape_at(rewards, np.zeros(1, np.int64), np.zeros(1, np.int64))
    with pytest.raises(ValueError, match="no reward statistics yet"):
        rrs.ReplayStats(10).shape_at(rewards, np.zeros(1, np.int64), np.zeros(1, np.int64))
