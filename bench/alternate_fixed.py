#!/usr/bin/python3
"""Fixed-λ JA against scipy.signal.filtfilt, alternated round by round (bench/RESULTS.md).

This project's VMs drift by ±30% within minutes, so a peer timed a few minutes before the C++
rows can be measured in a faster or slower period than they are. Each round here times
filtfilt of a 4th-order Butterworth on 10^6 × 2 samples (median of 5 calls, in this process),
then runs bench/ja_bench.cpp's fixed-λ rows for 10^6 × 2 (JaSmoother natural and corrected
ends, fresh ja_smooth natural) at once; the per-round ratios are what the target compares.

usage: bench/alternate_fixed.py BENCH_BINARY [ROUNDS]
"""
import json
import statistics
import subprocess
import sys
import time

import numpy as np
import scipy.signal as sig

binary = sys.argv[1]
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
rows = {
    "BM_JaSmootherFixedLambda/1000000/0": "JaSmoother, natural ends",
    "BM_JaSmootherFixedLambda/1000000/1": "JaSmoother, corrected ends",
    "BM_JaFixedLambda/1000000/1/0": "ja_smooth (fresh buffers), natural ends",
}
rng = np.random.default_rng(1)
t = np.arange(10**6) / 1000.0
y = np.column_stack([0.1 * np.sin(2 * t), 0.05 * np.cos(3 * t)]) + 0.001 * rng.standard_normal((10**6, 2))
b, a = sig.butter(4, 6.0, fs=1000.0)
peer, ours = [], {name: [] for name in rows}
for _ in range(rounds):
    times = []
    for _ in range(5):
        start = time.perf_counter()
        sig.filtfilt(b, a, y, axis=0)
        times.append(time.perf_counter() - start)
    peer.append(statistics.median(times) * 1e3)
    pattern = "|".join(rows)
    out = subprocess.run([binary, f"--benchmark_filter=^({pattern})$", "--benchmark_min_time=1", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    for entry in json.loads(out)["benchmarks"]:
        ours[entry["name"]].append(entry["real_time"])  # ms (the rows' unit)
print("| round | filtfilt (ms) | " + " | ".join(f"{label} (ms, ratio)" for label in rows.values()) + " |")
print("|---:|---:|" + "---:|" * len(rows))
for i in range(rounds):
    cells = " | ".join(f"{ours[name][i]:.1f} ({ours[name][i] / peer[i]:.2f})" for name in rows)
    print(f"| {i + 1} | {peer[i]:.1f} | {cells} |")
medians = " | ".join(f"{statistics.median(ours[n]):.1f} ({statistics.median([o / p for o, p in zip(ours[n], peer)]):.2f})" for n in rows)
print(f"| median | {statistics.median(peer):.1f} | {medians} |")
