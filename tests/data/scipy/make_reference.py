#!/usr/bin/python3
"""Reference vectors for the smoothing baselines, made once with Debian's python3-scipy.

Run from this folder: ./make_reference.py  (writes the *.csv files beside it). The C++ tests in
tests/smoothing/baselines_test.cpp compare motionkit's FIR, Butterworth, filtfilt, gradient and
Savitzky–Golay with these numbers. Inputs are fixed (stored in input.csv), so the files only
change when SciPy's algorithms do.
"""
import numpy as np
import scipy
import scipy.signal as sig

fs = 100.0
t = np.arange(300) / fs
rng = np.random.default_rng(20261213)
x = np.column_stack([
    0.1 * np.sin(2.1 * t) + 0.03 * np.sin(9.0 * t + 0.4) + 0.002 * rng.standard_normal(t.size),
    0.05 * np.cos(3.3 * t) + 0.01 * t + 0.002 * rng.standard_normal(t.size),
])


def save(name, columns, header):
    np.savetxt(name, np.column_stack(columns), delimiter=",", header=",".join(header), comments="", fmt="%.17g")


save("input.csv", [t, x[:, 0], x[:, 1]], ["t", "x", "y"])

fir = sig.firwin(25, 2.0, window="hamming", fs=fs)
save("firwin_25_2hz_hamming.csv", [fir], ["h"])
for window in ("hann", "blackman", "boxcar"):
    save(f"firwin_15_5hz_{window}.csv", [sig.firwin(15, 5.0, window=window, fs=fs)], ["h"])
fir_out = sig.filtfilt(fir, [1.0], x, axis=0)
save("fir_filtfilt.csv", [fir_out[:, 0], fir_out[:, 1]], ["x", "y"])
g1 = np.gradient(fir_out, t, axis=0)
g2 = np.gradient(g1, t, axis=0)
save("fir_gradient.csv", [g1[:, 0], g1[:, 1], g2[:, 0], g2[:, 1]], ["vx", "vy", "ax", "ay"])

for order, cutoff in ((2, 5.0), (4, 6.0), (6, 10.0)):
    b, a = sig.butter(order, cutoff, fs=fs)
    save(f"butter_{order}_{int(cutoff)}hz.csv", [b, a], ["b", "a"])
b, a = sig.butter(4, 6.0, fs=fs)
bw = sig.filtfilt(b, a, x, axis=0)
save("butter_filtfilt.csv", [bw[:, 0], bw[:, 1]], ["x", "y"])
save("lfilter_zi_butter_4_6hz.csv", [sig.lfilter_zi(b, a)], ["zi"])

tu = np.cumsum(np.r_[0.0, 0.01 + 0.004 * np.sin(np.arange(299))])
gu = np.gradient(x[:, 0], tu)
save("gradient_uneven.csv", [tu, gu], ["t", "g"])

cols = []
for deriv in range(6):
    out = sig.savgol_filter(x, 21, 5, deriv=deriv, delta=1.0 / fs, axis=0)
    cols += [out[:, 0], out[:, 1]]
save("savgol_21_5.csv", cols, [f"d{k}{c}" for k in range(6) for c in "xy"])
print("scipy", scipy.__version__)
