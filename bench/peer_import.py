#!/usr/bin/python3
"""Peer for `motionkit import` on tidy CSV: what a lab would script in Python.

pandas.read_csv (C parser) → one group per (subject, trial) with t [N] and raw [N, d] written
with h5py, the same layout motionkit writes. Usage: peer_import.py IN.csv OUT.h5
"""
import sys

import h5py
import pandas as pd


def main(source, target):
    frame = pd.read_csv(source)
    axes = [c for c in ("x", "y", "z") if c in frame.columns]
    with h5py.File(target, "w") as out:
        out.attrs["format"] = "motionkit"
        for (subject, trial), rows in frame.groupby(["subject", "trial"], sort=False):
            group = out.create_group(f"subjects/{subject}/trials/{trial}")
            group["t"] = rows["t"].to_numpy()
            group["raw"] = rows[axes].to_numpy()
            group.attrs["unit"] = "m"


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
