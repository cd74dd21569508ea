"""Independent SPARC / LDLJ reference for the reach-to-grasp recordings (issue 18 item 5).

For each trial of rtgData.txt: the samples flagged fingersOccluded = 1 dropped (as
`--invalid-when fingersOccluded=1`), and those motionkit's data-quality step removed
(`quality/flags` ≠ 0 in the results file: held values, spikes, jumps — e.g. the first sample of
several trials lies 60 mm off the next), the positions (indexX/Y/Zraw, mm; globalTime, ms)
interpolated linearly onto an even grid at the trial's median step, scipy.signal.butter(4,
fc / (fs / 2)) + filtfilt, speed by central differences (np.gradient); then SPARC and the
speed-based LDLJ of Balasubramanian et al. (2012, 2015), re-implemented here from the
published algorithm (not motionkit's code), on the grid samples inside each movement's window
[start_t, start_t + T_measured] read from a motionkit results file. The outward reach of a
trial is its first movement with L > 250 mm.

    /usr/bin/python3 bench/sparc_reference.py rtgData.txt results.h5 [--cutoff 10] [--csv out.csv]
        [--max-median-diff 0.3]

prints the per-movement comparison and the medians (motionkit's `sparc`, `ldlj` columns
against this reference).
"""
import argparse
import sys

import h5py
import numpy as np
import pandas as pd
from scipy.signal import butter, filtfilt


def spectral_arc_length(speed, fs, padlevel=4, fc=10.0, amp_th=0.05):
    """SPARC (Balasubramanian et al. 2015): arc length of the normalised magnitude spectrum of
    the zero-padded speed, over [0, fc] cut further to the last frequency whose magnitude is at
    least amp_th of the peak (and from the first such)."""
    n = len(speed)
    nfft = 2 ** int(np.ceil(np.log2(n)) + padlevel)
    freq = np.arange(nfft) * fs / nfft
    mag = np.abs(np.fft.fft(speed, nfft))
    mag = mag / mag.max()
    keep = freq <= fc
    freq, mag = freq[keep], mag[keep]
    above = np.flatnonzero(mag >= amp_th)
    freq, mag = freq[above[0]:above[-1] + 1], mag[above[0]:above[-1] + 1]
    df = np.diff(freq) / (freq[-1] - freq[0])
    return -np.sum(np.hypot(df, np.diff(mag)))


def log_dimensionless_jerk(speed, fs):
    """−ln |DJ|, DJ = −(N dt)³ / v_peak² Σ (Δ²v / dt²)² dt (the authors' convention)."""
    dt = 1.0 / fs
    second = np.diff(speed, 2) / dt ** 2
    dj = -(len(speed) * dt) ** 3 / np.max(np.abs(speed)) ** 2 * np.sum(second ** 2) * dt
    return -np.log(abs(dj))


def check_vectors():
    t = np.arange(-1, 1, 0.01)
    v = np.exp(-5 * t ** 2)
    assert abs(spectral_arc_length(v, 100.0) - -1.41403) < 1e-5
    assert abs(log_dimensionless_jerk(v, 100.0) - -5.81636) < 1e-5


def butterworth_speed(t, xyz, cutoff):
    dt = np.median(np.diff(t))
    n = int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1
    grid = t[0] + np.arange(n) * dt
    pos = np.column_stack([np.interp(grid, t, xyz[:, c]) for c in range(xyz.shape[1])])
    b, a = butter(4, cutoff / (0.5 / dt))
    smooth = filtfilt(b, a, pos, axis=0)
    speed = np.linalg.norm(np.gradient(smooth, dt, axis=0), axis=1)
    return grid, speed, 1.0 / dt


def main():
    p = argparse.ArgumentParser()
    p.add_argument("rtg")
    p.add_argument("results")
    p.add_argument("--cutoff", type=float, default=10.0)
    p.add_argument("--csv")
    p.add_argument("--max-median-diff", type=float,
                   help="exit 1 when motionkit's median SPARC differs from the reference's by more")
    args = p.parse_args()
    check_vectors()
    data = pd.read_csv(args.rtg, sep="\t")
    rows = []
    with h5py.File(args.results, "r") as f:
        for (subject, trial), g in data.groupby(["subjName", "trialN"], sort=False):
            path = "subjects/%s/trials/%s/invariants" % (subject, trial)
            if path not in f:
                continue
            inv = f[path][()]
            outward = [r for r in inv if r["L"] > 250]
            if not outward:
                continue
            r = outward[0]
            keep = g["fingersOccluded"].to_numpy() == 0
            flags = f["subjects/%s/trials/%s/quality/flags" % (subject, trial)][()]
            if len(flags) != len(g):
                sys.exit("%s/%s: %d quality flags for %d rows" % (subject, trial, len(flags), len(g)))
            g = g[keep & (flags == 0)]
            t = g["globalTime"].to_numpy() / 1000.0
            xyz = g[["indexXraw", "indexYraw", "indexZraw"]].to_numpy()
            grid, speed, fs = butterworth_speed(t, xyz, args.cutoff)
            start, stop = r["start_t"], r["start_t"] + r["T_measured"]
            inside = (grid >= start) & (grid <= stop)
            if inside.sum() < 4:
                continue
            v = speed[inside]
            rows.append(dict(subject=subject, trial=trial, start_t=start, stop_t=stop,
                             sparc=r["sparc"], sparc_ref=spectral_arc_length(v, fs),
                             ldlj=r["ldlj"], ldlj_ref=log_dimensionless_jerk(v, fs)))
    out = pd.DataFrame(rows)
    if out.empty:
        sys.exit("no outward reach found in " + args.results)
    out["sparc_diff"] = out["sparc"] - out["sparc_ref"]
    out["ldlj_diff"] = out["ldlj"] - out["ldlj_ref"]
    if args.csv:
        out.to_csv(args.csv, index=False)
    print("outward reaches: %d" % len(out))
    print("median sparc %.4f  reference (butterworth %g Hz) %.4f  median |diff| %.4f  max |diff| %.4f"
          % (out.sparc.median(), args.cutoff, out.sparc_ref.median(), out.sparc_diff.abs().median(),
             out.sparc_diff.abs().max()))
    print("median ldlj %.4f  reference %.4f  median |diff| %.4f  max |diff| %.4f"
          % (out.ldlj.median(), out.ldlj_ref.median(), out.ldlj_diff.abs().median(), out.ldlj_diff.abs().max()))
    print("movements with |sparc diff| > 0.1: %d" % (out.sparc_diff.abs() > 0.1).sum())
    if out.sparc.isna().any():
        sys.exit("%d outward reaches without a motionkit SPARC" % out.sparc.isna().sum())
    if args.max_median_diff is not None and abs(out.sparc.median() - out.sparc_ref.median()) > args.max_median_diff:
        sys.exit("median SPARC %.4f vs reference %.4f: more than %g apart"
                 % (out.sparc.median(), out.sparc_ref.median(), args.max_median_diff))


if __name__ == "__main__":
    main()
