#!/usr/bin/python3
"""Peer for bench/rtjamg_bench.cpp: one RTJAMG control step in NumPy/SciPy, the same algorithm
(the window as a quintic, the 6 × 6 mode system factorised once with scipy.linalg.lu_factor,
the plan's mean velocity over the step). Prints microseconds per step.
"""
import math
import time

import numpy as np
from scipy.linalg import lu_factor, lu_solve

LAMBDA, W, DT = 100.0, 0.2, 0.01
THETA = LAMBDA * math.sqrt(3) / 2


def modes(t, order):
    dec, ris = complex(-LAMBDA / 2, THETA), complex(LAMBDA / 2, THETA)
    d = dec ** order * np.exp(dec * t)
    g = ris ** order * np.exp(ris * (t - W))
    return np.array([LAMBDA ** order * math.exp(LAMBDA * (t - W)), (-LAMBDA) ** order * math.exp(-LAMBDA * t),
                     d.real, d.imag, g.real, g.imag])


M = np.array([modes(tb, j) / LAMBDA ** j for tb in (0.0, W) for j in range(3)])
LU = lu_factor(M)


def quintic(a, b, T):
    """Coefficients (6 × d) of the quintic from state a to state b (position, velocity, acceleration)."""
    dx = b[0] - a[0] - a[1] * T - a[2] * T * T / 2
    dv = b[1] - a[1] - a[2] * T
    da = b[2] - a[2]
    return np.array([a[0], a[1], a[2] / 2, (20 * dx - 8 * T * dv + T * T * da) / (2 * T ** 3),
                     (-30 * dx + 14 * T * dv - 2 * T * T * da) / (2 * T ** 4),
                     (12 * dx - 6 * T * dv + T * T * da) / (2 * T ** 5)])


def poly(c, t, order):
    out = np.zeros(c.shape[1])
    for i in range(order, 6):
        out += math.perm(i, order) * c[i] * t ** (i - order)
    return out


def step(template_from, template_to, x, v):
    p = quintic(template_from, template_to, W)
    zero = np.zeros_like(x)
    rhs = []
    for tb, state in ((0.0, (x, v, zero)), (W, (template_to[0], template_to[1], zero))):
        for j in range(3):
            rhs.append((state[j] - poly(p, tb, j)) / LAMBDA ** j)
    c = lu_solve(LU, np.array(rhs))
    nxt = poly(p, DT, 0) + modes(DT, 0) @ c
    return (nxt - x) / DT


def main():
    a = (np.array([1.0, 2.0]), np.array([3.0, 4.0]), np.array([0.5, 0.1]))
    b = (np.array([2.0, 1.0]), np.array([0.0, 1.0]), np.array([0.2, 0.3]))
    x, v = np.array([1.1, 2.0]), np.array([3.0, 4.1])
    n = 20000
    start = time.perf_counter()
    for _ in range(n):
        step(a, b, x, v)
    print(f"numpy rtjamg step: {1e6 * (time.perf_counter() - start) / n:.1f} us")


if __name__ == "__main__":
    main()
