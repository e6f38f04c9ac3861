"""Type stubs of the extension module ``rrs._rrs`` (re-exported by ``rrs``)."""

import os
from typing import Literal, Optional, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

DType = Literal["float32", "float64", "i16f16", "i32f32"]
Scale = Literal["max", "max_abs", "std"]
ActivationName = Literal["exact", "rational"]
Variant = Literal["rrs", "normalize", "centering", "none"]
Alpha = Union[Literal["auto"], float, None]
FloatArray = Union[npt.NDArray[np.float32], npt.NDArray[np.float64]]

class Summary(TypedDict):
    count: int
    mean: float
    std: float
    min: float
    max: float

class Shaper:
    """RRS for one reward stream: rrs-core's shaper.

    ``alpha`` is ``"auto"`` (the default: the adaptive rule over ``alpha_window`` steps in
    ``[alpha_min, alpha_max]``) or a positive number. ``scale`` is ``scale_D``: ``"max"`` (the
    paper's), ``"max_abs"`` or ``"std"``; ``eps`` its floor (default ``1e-8``, one LSB in
    fixed point). ``activation``: ``"exact"`` (floats) or ``"rational"`` (the exp/log-free
    form; the only one, and the default, in fixed point). ``window=None`` keeps statistics of
    every reward; an integer keeps exact statistics of the last ``window`` rewards.

    Every method takes a 1-D, non-empty float32 or float64 array and returns an array of the
    same dtype; rewards are converted to the shaper's ``dtype`` (float64 to float32 rounds
    to nearest; fixed point refuses values outside its range). NaN, infinite, out-of-range
    rewards raise ``ValueError`` and change nothing; other dtypes and non-arrays raise
    ``TypeError``. The GIL is released for batches of 64 rewards or more.

    >>> import numpy as np, rrs
    >>> s = rrs.Shaper("float64", alpha=1.0, window=100)
    >>> s.observe(np.array([1.0, 2.0, 3.0]))
    >>> s.shape(np.array([1.0, 3.0])).round(4)
    array([0.2255, 0.509 ])
    """

    def __init__(
        self,
        dtype: DType = "float32",
        *,
        alpha: Alpha = None,
        alpha_window: int = 100_000,
        alpha_min: float = 0.5,
        alpha_max: float = 1.0,
        scale: Scale = "max",
        eps: Optional[float] = None,
        activation: Optional[ActivationName] = None,
        window: Optional[int] = None,
    ) -> None: ...
    def observe(self, rewards: FloatArray) -> None:
        """Adds the rewards to the statistics in order, one alpha-rule step each."""
    def shape(self, rewards: FloatArray, out: Optional[FloatArray] = None) -> FloatArray:
        """The rewards shaped with the current statistics and alpha; changes nothing. With
        ``out`` (a writeable 1-D array of the rewards' dtype and length, ``rewards`` itself for
        in place) the results go there and ``out`` is returned."""
    def step(self, rewards: FloatArray) -> FloatArray:
        """Observe then shape each reward in turn (the stream contract)."""
    def reset(self) -> None:
        """Forgets every reward and restarts the alpha rule."""
    def summary(self) -> Optional[Summary]:
        """count, mean, std (ddof 0), min, max; None before the first reward."""
    @property
    def alpha(self) -> float: ...
    @property
    def count(self) -> int: ...
    @property
    def dtype(self) -> DType: ...
    @property
    def window(self) -> Optional[int]: ...
    def to_bytes(self) -> bytes:
        """The state (rrs-std's checksummed checkpoint format)."""
    @staticmethod
    def from_bytes(data: bytes) -> "Shaper":
        """A shaper from ``to_bytes``; it continues bit-identically."""
    def save(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes the state to a file, atomically."""
    @staticmethod
    def load(path: Union[str, os.PathLike[str]]) -> "Shaper":
        """A shaper from a file written by ``save``."""
    def __eq__(self, other: object) -> bool: ...

class ReplayStats:
    """Exact statistics of a ring buffer's last ``capacity`` rewards (rrs-std), and the
    shaping of sampled batches with them.

    ``push`` stores rewards in arrival order, evicting the oldest once full, and steps the
    alpha rule once per reward; ``shape`` maps sampled rewards with the statistics now.
    ``variant``: ``"rrs"`` (default), ``"normalize"``, ``"centering"`` or ``"none"``; the
    other options are those of :class:`Shaper`.

    >>> import numpy as np, rrs
    >>> stats = rrs.ReplayStats(3, alpha=1.0)
    >>> stats.push(np.array([10.0, 1.0, 2.0, 3.0], dtype=np.float32))
    >>> stats.summary()["max"], len(stats)
    (3.0, 3)
    """

    def __init__(
        self,
        capacity: int,
        dtype: DType = "float32",
        *,
        variant: Variant = "rrs",
        alpha: Alpha = None,
        alpha_window: int = 100_000,
        alpha_min: float = 0.5,
        alpha_max: float = 1.0,
        scale: Scale = "max",
        eps: Optional[float] = None,
        activation: Optional[ActivationName] = None,
    ) -> None: ...
    def push(self, rewards: FloatArray) -> None:
        """Stores the rewards in order (evicting the oldest once full)."""
    def shape(self, rewards: FloatArray, out: Optional[FloatArray] = None) -> FloatArray:
        """Sampled rewards shaped with the statistics now; changes nothing. With ``out`` (a
        writeable 1-D array of the rewards' dtype and length, ``rewards`` itself for in
        place) the results go there and ``out`` is returned."""
    def shape_at(
        self, rewards: FloatArray, rows: npt.NDArray[np.int64], cols: npt.NDArray[np.int64]
    ) -> FloatArray:
        """``rewards[rows, cols]`` shaped with the statistics now, as a new ``(len, 1)``
        array: a replay buffer's ``(size, n_envs)`` reward array (of the statistics' dtype,
        float32 or float64) read at a minibatch's indices (1-D int64 arrays) and shaped in one
        call; bit for bit ``shape(rewards[rows, cols]).reshape(-1, 1)``."""
    def summary(self) -> Optional[Summary]:
        """count, mean, std (ddof 0), min, max of the rewards held; None when empty."""
    def values(self) -> FloatArray:
        """The rewards held, oldest first (float64 for fixed point)."""
    def clear(self) -> None: ...
    def __len__(self) -> int: ...
    @property
    def capacity(self) -> int: ...
    @property
    def head(self) -> int: ...
    @property
    def alpha(self) -> Optional[float]: ...
    @property
    def variant(self) -> Variant: ...
    @property
    def dtype(self) -> DType: ...
    def to_bytes(self) -> bytes: ...
    @staticmethod
    def from_bytes(data: bytes) -> "ReplayStats": ...
    def save(self, path: Union[str, os.PathLike[str]]) -> None: ...
    @staticmethod
    def load(path: Union[str, os.PathLike[str]]) -> "ReplayStats": ...
    def __eq__(self, other: object) -> bool: ...
