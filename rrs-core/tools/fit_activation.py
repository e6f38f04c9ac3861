#!/usr/bin/env python3
"""Fits the two short polynomials behind rrs-core's exp/log-free activation.

    e = e^-|u| = 2^-k * p(f),   k = floor(|u| log2 e), f = frac(|u| log2 e),  p(f) ~ 2^-f
    ln(1 + e)  = e * q(e),      q(e) ~ ln(1 + e) / e on [0, 1]

p is fitted as 1 - f/2 + f(1-f) r(f), so p(0) = 1 and p(1) = 1/2 hold exactly and e^-|u| is
continuous across the range-reduction seams (what keeps g monotone there). q is fitted as
1 + e s(e), so q(0) = 1 and the far-negative tail keeps its relative accuracy.
Least squares on dense Chebyshev nodes (near-minimax). Prints Rust arrays, lowest degree
first, and the max abs error of g = sigmoid * softplus evaluated with them in f64.

Usage: python3 rrs-core/tools/fit_activation.py [DEG_P] [DEG_Q]   (needs numpy)
"""
import sys
import numpy as np

DEG_P = int(sys.argv[1]) if len(sys.argv) > 1 else 7
DEG_Q = int(sys.argv[2]) if len(sys.argv) > 2 else 8

def cheb_nodes(n, a, b):
    k = np.arange(n)
    return (a + b) / 2 + (b - a) / 2 * np.cos((2 * k + 1) * np.pi / (2 * n))

# p(f) = 1 - f/2 + f(1-f) r(f); fit r (degree DEG_P - 2) minimising |p - 2^-f|.
f = cheb_nodes(4000, 0.0, 1.0)
w = f * (1 - f)
target = (2.0 ** -f - 1 + f / 2)
A = np.stack([w * f ** i for i in range(DEG_P - 1)], axis=1)
r = np.linalg.lstsq(A, target, rcond=None)[0]
p = np.zeros(DEG_P + 1)
p[0], p[1] = 1.0, -0.5
for i, c in enumerate(r):  # f(1-f) f^i = f^(i+1) - f^(i+2)
    p[i + 1] += c
    p[i + 2] -= c

# q(e) = 1 + e s(e); fit s (degree DEG_Q - 1) minimising |e q(e) - ln(1+e)|.
e = cheb_nodes(4000, 0.0, 1.0)
target = np.log1p(e) - e
A = np.stack([e ** (i + 2) for i in range(DEG_Q)], axis=1)
s = np.linalg.lstsq(A, target, rcond=None)[0]
q = np.concatenate([[1.0], s])

def horner(c, x):
    y = np.zeros_like(x) + c[-1]
    for ci in c[-2::-1]:
        y = y * x + ci
    return y

def g_exact(u):
    en = np.exp(-np.abs(u))
    sp = np.maximum(u, 0) + np.log1p(en)
    sg = np.where(u >= 0, 1 / (1 + en), en / (1 + en))
    return sg * sp

def g_rational(u):
    v = np.abs(u) * np.log2(np.e)
    k = np.floor(v)
    fr = v - k
    en = horner(p, fr) * 2.0 ** -k
    lp = en * horner(q, en)
    return np.where(u >= 0, (u + lp) / (1 + en), en * lp / (1 + en))

u = np.linspace(-40, 40, 2_000_001)
err = np.abs(g_rational(u) - g_exact(u))
print(f"// p degree {DEG_P}: max |p(f) - 2^-f| = {np.max(np.abs(horner(p, f) - 2.0 ** -f)):.3e}")
print(f"// q degree {DEG_Q}: max |e q(e) - ln(1+e)| = {np.max(np.abs(e * horner(q, e) - np.log1p(e))):.3e}")
print(f"// g on [-40, 40] (f64): max abs err {err.max():.3e}, monotone: {bool(np.all(np.diff(g_rational(u)) >= 0))}")
fmt = lambda c: ", ".join(repr(float(x)) for x in c)
print(f"pub(crate) const EXP2_NEG: [f64; {len(p)}] = [{fmt(p)}];")
print(f"pub(crate) const LOG1P_RATIO: [f64; {len(q)}] = [{fmt(q)}];")
