"""Independent numpy reference of the discrete FOPID law (paper eq. 22), written from the formulas.

Nothing here is taken from the Rust code: only the published definitions.

Grünwald–Letnikov (GL) operator of order α (α < 0: fractional integral) at sample k, period T:

    GL^α x (k) = T^-α · Σ_{j=0..m} w_j^(α) x(k−j),   w_0 = 1,  w_j = w_{j−1} (1 − (α+1)/j),

with m = k (full memory: the whole history including the current sample k) or m = min(k, L)
(short memory of L samples: L+1 terms, j = 0..L).

FOPID law, e = setpoint − measurement:

    u(k) = Kp e(k) + Ki · I(k) + Kd · GL^μ e (k).

Integral term I(k) (split so that it keeps true integral action even with short memory):
s^-λ = s^(n−λ) / s^n, n = ceil(λ):
n exact running integrators (backward rectangle, c(k) = c(k−1) + T x(k), i.e. GL of order −1)
followed by a GL derivative of order n−λ ∈ [0, 1). With full memory the composition equals the
direct GL of order −λ (the generating functions multiply: (1−z)^(n−λ)·(1−z)^−n = (1−z)^−λ), so the
full-memory reference uses the direct formula. With short memory the window applies to the
derivative of order n−λ only; integrators and the FIR window are linear time-invariant and
commute, so "integrate, then windowed GL^(n−λ)" is the exact discrete definition whatever order
an implementation applies them in.
"""

from __future__ import annotations

import math

import numpy as np


def gl_weights(alpha: float, count: int) -> np.ndarray:
    """w_0..w_{count−1} of GL order ``alpha``: w_0 = 1, w_j = w_{j−1}(1 − (α+1)/j)."""
    w = np.empty(count)
    w[0] = 1.0
    for j in range(1, count):
        w[j] = w[j - 1] * (1.0 - (alpha + 1.0) / j)
    return w


def gl_matrix(alpha: float, n: int, ts: float, memory_length: int = 0) -> np.ndarray:
    """Lower-triangular G with (G x)(k) = T^-α Σ_{j=0..m} w_j x(k−j), m = k or min(k, L)."""
    terms = n if memory_length == 0 else min(n, memory_length + 1)
    w = gl_weights(alpha, terms) * ts ** (-alpha)
    g = np.zeros((n, n))
    for j in range(terms):
        g += np.diag(np.full(n - j, w[j]), -j)
    return g


def integrator_matrix(n: int, ts: float) -> np.ndarray:
    """Backward-rectangle running integral c(k) = c(k−1) + T x(k), c(−1) = 0, as a matrix."""
    return ts * np.tril(np.ones((n, n)))


def integral_matrix(lam: float, n: int, ts: float, memory_length: int = 0) -> np.ndarray:
    """D^−λ: direct GL^−λ for full memory; ceil(λ) integrators then windowed GL^(n−λ) otherwise."""
    if memory_length == 0:
        return gl_matrix(-lam, n, ts)
    order = math.ceil(lam)
    return gl_matrix(order - lam, n, ts, memory_length) @ np.linalg.matrix_power(
        integrator_matrix(n, ts), order
    )


def fopid_matrix(
    n: int,
    *,
    kp: float,
    ki: float,
    kd: float,
    lam: float,
    mu: float,
    ts: float,
    memory_length: int = 0,
) -> np.ndarray:
    """A with u = A e over samples 0..n−1 (no output limits, derivative filter or error wrap).

    Row k holds the weights of e(0..k) in u(k); the diagonal A[k, k] is the weight of the
    current sample (the direct feedthrough).
    """
    return (
        kp * np.eye(n)
        + ki * integral_matrix(lam, n, ts, memory_length)
        + kd * gl_matrix(mu, n, ts, memory_length)
    )
