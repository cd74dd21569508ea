"""Peer for bench/fit_bench.cpp: the same minimum-jerk fit of a 1-s movement (200 Hz, 2-D,
20 cm, 0.3 mm noise, 0.1 s rest each side) with scipy.optimize.least_squares (trust-region
reflective, 2-point finite-difference Jacobian), and 10,000 of them in one process.
Prints median times; bench/RESULTS.md records the ratios."""
import time
import numpy as np
from scipy.optimize import least_squares

t = np.linspace(0, 1.2, 241)
direction = np.array([0.8, 0.6])


def profile(tau):
    tau = np.clip(tau, 0.0, 1.0)
    return tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)


def movement(seed):
    rng = np.random.default_rng(seed)
    x = np.outer(profile((t - 0.1) / 1.0), 0.2 * direction)
    return x + rng.normal(0, 0.0003, x.shape)


def residuals(p, x):
    t0, T = p[0], p[1]
    start, end = p[2:4], p[4:6]
    return (start + np.outer(profile((t - t0) / T), end - start) - x).ravel()


def fit(x):
    p0 = np.r_[0.159 - 0.0594 * 0.882 / 0.881, 0.882 / 0.881, x[0], x[-1]]
    return least_squares(residuals, p0, args=(x,), bounds=([-np.inf, 0.01, -np.inf, -np.inf, -np.inf, -np.inf], np.inf))


x = movement(1)
times = []
for _ in range(200):
    start = time.perf_counter()
    r = fit(x)
    times.append(time.perf_counter() - start)
print(f"scipy least_squares minimum-jerk fit: median {1e6 * np.median(times):.0f} us (T = {r.x[1]:.5f})")
data = [movement(i) for i in range(10000)]
start = time.perf_counter()
for x in data:
    fit(x)
print(f"scipy least_squares, 10,000 minimum-jerk fits, one process: {time.perf_counter() - start:.1f} s")
