#!/usr/bin/python3
"""SciPy peers for the JA speed targets, on the same data as bench/ja_bench.cpp
(n samples × 2 at 1 kHz: slow sinusoids plus 1 mm noise).

- scipy.signal.filtfilt of a 4th-order Butterworth, position only, 10^6 × 2 (median of 5)
- scipy.interpolate.make_smoothing_spline (GCV), 10^5 samples, one coordinate (one run)
"""
import time

import numpy as np
import scipy
import scipy.signal as sig
from scipy.interpolate import make_smoothing_spline


def data(n):
    rng = np.random.default_rng(1)
    t = np.arange(n) / 1000.0
    y = np.column_stack([0.1 * np.sin(2 * t), 0.05 * np.cos(3 * t)]) + 0.001 * rng.standard_normal((n, 2))
    return t, y


t, y = data(10**6)
b, a = sig.butter(4, 6.0, fs=1000.0)
times = []
for _ in range(5):
    start = time.perf_counter()
    sig.filtfilt(b, a, y, axis=0)
    times.append(time.perf_counter() - start)
print(f"scipy {scipy.__version__} filtfilt butter(4) 1e6x2: median {sorted(times)[2] * 1e3:.1f} ms")
t, y = data(10**5)
start = time.perf_counter()
make_smoothing_spline(t, y[:, 0])
print(f"scipy make_smoothing_spline (GCV) 1e5: {time.perf_counter() - start:.2f} s")
