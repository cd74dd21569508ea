#!/usr/bin/python3
"""Peer for `motionkit denoise --method ja --lambda 25` end to end: read a motionkit HDF5 trial
with h5py, Butterworth filtfilt, five numpy.gradient calls, write with h5py.
Usage: peer_denoise.py IN.h5 OUT.h5"""
import sys

import h5py
import numpy as np
import scipy.signal as sig

with h5py.File(sys.argv[1], "r") as f:
    trial = f["subjects/S01/trials/sines001"]
    t, raw = trial["t"][()], trial["raw"][()]
b, a = sig.butter(4, 6.0, fs=1.0 / np.median(np.diff(t)))
out = [sig.filtfilt(b, a, raw, axis=0)]
for _ in range(5):
    out.append(np.gradient(out[-1], t, axis=0))
with h5py.File(sys.argv[2], "w") as f:
    g = f.create_group("subjects/S01/trials/sines001/smooth")
    for name, values in zip(["position", "velocity", "acceleration", "jerk", "snap", "crackle"], out):
        g[name] = values
