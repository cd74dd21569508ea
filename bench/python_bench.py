"""The Python package's cost over the C++ call, and its peers in the same run (issue 21).

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--samples 1000000] [--repeats 5]

Prints, for an N × 2 noisy reach at 1 kHz: motionkit.smooth's wall time and the C++ smooth()
inside it (library_seconds), so the binding's overhead (conversion in, numpy arrays out); SciPy's
filtfilt (4th-order Butterworth, 10 Hz) and make_smoothing_spline (GCV λ, two coordinates) on
the same data; and four trials smoothed on one thread and on two (ThreadPoolExecutor).
Medians of the repeats.
"""

import argparse
import concurrent.futures
import statistics
import time

import numpy as np
import scipy
from scipy import interpolate, signal

import motionkit as mk


def data(n, seed=1):
    rate = 1000.0
    t = np.arange(n) / rate
    # Reaches out and back, 1 s each: minimum-jerk, continuous, at rest at the turns.
    phase = t % 2.0
    tau = np.where(phase < 1.0, phase, phase - 1.0)
    mj = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    s = np.where(phase < 1.0, mj, 1.0 - mj)
    rng = np.random.default_rng(seed)
    x = np.column_stack([0.3 * s, 0.1 * s]) + 0.0005 * rng.standard_normal((n, 2))
    return t, x


def median_time(f, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--samples", type=int, default=1_000_000)
    p.add_argument("--repeats", type=int, default=5)
    a = p.parse_args()
    t, x = data(a.samples)
    trial = mk.from_arrays(t, x)
    print(f"N = {a.samples} × 2, 1 kHz; numpy {np.__version__}, scipy {scipy.__version__}, motionkit {mk.__version__}")
    for lam, name in ((60.0, "fixed λ = 60 1/s"), ("auto", "automatic λ per order")):
        walls, insides = [], []
        for _ in range(a.repeats):
            start = time.perf_counter()
            r = mk._motionkit._smooth(trial, {"lam": lam})
            mk.Smoothed(r)
            walls.append(time.perf_counter() - start)
            insides.append(r["library_seconds"])
        wall, inside = statistics.median(walls), statistics.median(insides)
        print(f"motionkit.smooth ({name}) on a Trial: {wall:.3f} s, of which the C++ smooth() {inside:.3f} s: "
              f"binding overhead {100 * (wall - inside) / inside:.1f} %")
        full, _ = median_time(lambda: mk.smooth(t, x, lam=lam), a.repeats)
        print(f"motionkit.smooth ({name}) on the arrays (a Trial made from them first): {full:.3f} s: "
              f"{100 * (full - inside) / inside:.1f} % over the C++ call")
    b, aa = signal.butter(4, 10.0, fs=1000.0)
    ff, _ = median_time(lambda: signal.filtfilt(b, aa, x, axis=0), a.repeats)
    print(f"scipy.signal.filtfilt (Butterworth 4, 10 Hz): {ff:.3f} s")
    m = min(a.samples, 20_000)
    ss, _ = median_time(lambda: [interpolate.make_smoothing_spline(t[:m], x[:m, c]) for c in range(2)], 1)
    print(f"scipy.interpolate.make_smoothing_spline (GCV, {m} samples × 2): {ss:.3f} s; "
          f"motionkit.smooth, automatic λ, same {m} samples: "
          f"{median_time(lambda: mk.smooth(t[:m], x[:m]), a.repeats)[0]:.3f} s")
    # Serial and threaded runs alternate, so that both see the same drift of the machine's
    # speed; the process CPU time over the wall time says how many cores were busy.
    trials = [data(a.samples // 4, seed=s) for s in range(4)]
    one, two, busy = [], [], []
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        for _ in range(a.repeats):
            start = time.perf_counter()
            [mk.smooth(*tx) for tx in trials]
            one.append(time.perf_counter() - start)
            start, cpu = time.perf_counter(), time.process_time()
            list(pool.map(lambda tx: mk.smooth(*tx), trials))
            two.append(time.perf_counter() - start)
            busy.append((time.process_time() - cpu) / two[-1])
    one, two = statistics.median(one), statistics.median(two)
    print(f"4 trials of {a.samples // 4}: one thread {one:.3f} s, two threads {two:.3f} s ({one / two:.2f}×; "
          f"CPU time / wall time of the threaded runs {min(busy):.2f}–{max(busy):.2f})")


if __name__ == "__main__":
    main()
