"""An independent NumPy implementation of RRS (docs/algorithm.md), for the tests.

Written from the algorithm's definition, not from the Rust code: statistics by NumPy over the
rewards they cover, the closed-form activation in float64, the adaptive alpha rule as the
paper states it.
"""

import numpy as np

TINY64 = np.finfo(np.float64).tiny


def stats(values, q=None):
    """count, mean, population std, min, max of a 1-D array (float64); `q` rounds each
    statistic to the representation of a fixed-point type (they are exact, rounded once)."""
    v = np.asarray(values, dtype=np.float64)
    s = {"mean": v.mean(), "std": v.std(), "min": v.min(), "max": v.max()}
    if q is not None:
        s = {k: float(q(x)) for k, x in s.items()}
    return {"count": v.size, **s}


def scale_of(s, scale, eps):
    """scale_D: 'max' (max_D, or max |.| when max_D <= 0), 'max_abs', 'std'; floored at eps."""
    if scale == "max" and s["max"] > 0:
        value = s["max"]
    elif scale in ("max", "max_abs"):
        value = max(abs(s["min"]), abs(s["max"]))
    else:
        value = s["std"]
    return max(value, eps)


def g(u):
    """sigmoid(u) * softplus(u), stably."""
    u = np.asarray(u, dtype=np.float64)
    e = np.exp(-np.abs(u))
    softplus = np.maximum(u, 0.0) + np.log1p(e)
    sigmoid = np.where(u >= 0, 1.0 / (1.0 + e), e / (1.0 + e))
    return sigmoid * softplus


def f_alpha(x, alpha):
    """The RRS activation g(alpha x) / alpha, at least the smallest normal float."""
    return np.maximum(g(alpha * np.asarray(x, dtype=np.float64)) / alpha, TINY64)


def shape(rewards, s, alpha, scale="max", eps=1e-8, variant="rrs"):
    """Shaped rewards for the statistics `s` and this alpha."""
    r = np.asarray(rewards, dtype=np.float64)
    if variant == "none":
        return r
    if variant == "centering":
        return r - s["mean"]
    x = (r - s["mean"]) / scale_of(s, scale, eps)
    return x if variant == "normalize" else f_alpha(x, alpha)


def sigmoid(z):
    return 1.0 / (1.0 + np.exp(-z))


class Stream:
    """The stream shaper: statistics of every reward so far (or the last `window`), the
    adaptive alpha rule stepped once per reward with the std after it."""

    def __init__(self, alpha="auto", alpha_window=100_000, alpha_min=0.5, alpha_max=1.0,
                 scale="max", eps=1e-8, window=None, q=None):
        self.fixed = None if alpha == "auto" else float(alpha)
        self.alpha = self.fixed if self.fixed is not None else alpha_max
        self.rule = (alpha_window, alpha_min, alpha_max)
        self.scale, self.eps, self.window, self.q = scale, eps, window, q
        self.seen = []
        self.xi, self.n = 0.0, 0

    def contents(self):
        return self.seen if self.window is None else self.seen[-self.window:]

    def observe_one(self, r):
        self.seen.append(float(r))
        if self.fixed is not None:
            return
        std = stats(self.contents(), self.q)["std"]
        if std > 0:
            self.xi += 1.0 / std
        self.n += 1
        w, lo, hi = self.rule
        if self.n >= w:
            self.alpha = lo + (hi - lo) * sigmoid(self.xi / w)
            self.xi, self.n = 0.0, 0

    def shape(self, rewards):
        return shape(rewards, stats(self.contents(), self.q), self.alpha, self.scale, self.eps)

    def step(self, rewards):
        out = []
        for r in np.asarray(rewards, dtype=np.float64):
            self.observe_one(r)
            out.append(self.shape([r])[0])
        return np.array(out)
