"""Peak grip aperture on rtgData.txt (issue 24): motionkit's against an independent reference.

motionkit: a results file of

    motionkit run rtgData.txt --columns t=globalTime,index.x=indexXraw,index.y=indexYraw,
        index.z=indexZraw,thumb.x=thumbXraw,thumb.y=thumbYraw,thumb.z=thumbZraw,trial=trialN,
        subject=subjName --time-unit ms --unit mm --invalid-when fingersOccluded=1
        --derive 'aperture=distance(index,thumb)' -o rtg.h5

per trial N: the reach is the first movement of trial N_index (motionkit's segmentation of the
index marker) with amplitude > 250 mm, [onset_t, offset_t]; the peak aperture is the largest
value of N_aperture's smoothed position (smooth/position, 1-D, mm) inside it, and its time.

Reference (none of motionkit's code or results): the raw columns (globalTime ms, index/thumb
X/Y/Z raw, mm), rows with fingersOccluded = 1 dropped, and a first row more than 20 mm from the
second (the tracker's stale first frame) dropped; both markers interpolated linearly onto an
even grid at the trial's median step, each coordinate low-passed by scipy.signal.butter(2, 6 Hz)
+ filtfilt (4th order zero phase), the aperture |index − thumb| of the filtered markers, index
speed by np.gradient. The reach: the first speed peak above half the trial's largest speed whose
window — from the last sample below 5% of that peak before it to the first below 5% after it —
spans more than 250 mm (a brief spike does not); the peak aperture the largest aperture inside.

    /usr/bin/python3 bench/aperture_reference.py rtgData.txt rtg.h5 [--csv per_trial.csv]

prints one line per trial and the medians and IQRs of both.
"""
import argparse

import h5py
import numpy as np
import pandas as pd
from scipy.signal import butter, filtfilt


def motionkit_peaks(h5_path, subject):
    out = {}
    with h5py.File(h5_path, "r") as f:
        trials = f[f"subjects/{subject}/trials"]
        for name in trials:
            if not name.endswith("_aperture"):
                continue
            n = name[: -len("_aperture")]
            moves = trials[f"{n}_index/movements"][()]
            reach = [m for m in moves if m["amplitude"] > 250]
            if not reach:
                continue
            onset, offset = float(reach[0]["onset_t"]), float(reach[0]["offset_t"])
            g = trials[name]
            t = g["smooth/t"][()] if "smooth/t" in g else g["t"][()]
            a = g["smooth/position"][()].reshape(len(t), -1)[:, 0]
            inside = (t >= onset) & (t <= offset) & np.isfinite(a)
            i = np.flatnonzero(inside)[np.argmax(a[inside])]
            out[int(n)] = dict(onset=onset, mt=offset - onset, peak=a[i], t_peak=t[i] - onset)
    return out


def reference_peaks(txt_path, cutoff=6.0):
    data = pd.read_csv(txt_path, sep="\t")
    out = {}
    for n, rows in data.groupby("trialN", sort=True):
        rows = rows[rows["fingersOccluded"] != 1]
        t = rows["globalTime"].to_numpy() / 1000.0
        index = rows[["indexXraw", "indexYraw", "indexZraw"]].to_numpy()
        thumb = rows[["thumbXraw", "thumbYraw", "thumbZraw"]].to_numpy()
        if np.linalg.norm(index[1] - index[0]) > 20 or np.linalg.norm(thumb[1] - thumb[0]) > 20:
            t, index, thumb = t[1:], index[1:], thumb[1:]
        step = np.median(np.diff(t))
        grid = np.arange(t[0], t[-1] + step / 2, step)
        b, a = butter(2, cutoff / (0.5 / step))

        def smooth(p):
            return np.column_stack([filtfilt(b, a, np.interp(grid, t, p[:, k])) for k in range(3)])

        si, st = smooth(index), smooth(thumb)
        aperture = np.linalg.norm(si - st, axis=1)
        speed = np.linalg.norm(np.gradient(si, step, axis=0), axis=1)
        window = None
        for first in np.flatnonzero(speed > 0.5 * speed.max()):
            if window and first <= window[1]:
                continue
            top = first
            while top + 1 < len(speed) and speed[top + 1] >= speed[top]:
                top += 1
            threshold = 0.05 * speed[top]
            start = top
            while start > 0 and speed[start] > threshold:
                start -= 1
            end = top
            while end + 1 < len(speed) and speed[end] > threshold:
                end += 1
            window = (start, end)
            if np.linalg.norm(si[end] - si[start]) > 250:
                break
        start, end = window
        i = start + np.argmax(aperture[start : end + 1])
        out[int(n)] = dict(onset=grid[start], mt=grid[end] - grid[start], peak=aperture[i], t_peak=grid[i] - grid[start])
    return out


def summary(values):
    q1, med, q3 = np.percentile(values, [25, 50, 75])
    return f"median {med:.3f}, IQR {q1:.3f}–{q3:.3f} (n = {len(values)})"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("txt")
    parser.add_argument("h5")
    parser.add_argument("--subject", default="cc25")
    parser.add_argument("--csv")
    args = parser.parse_args()
    mk = motionkit_peaks(args.h5, args.subject)
    ref = reference_peaks(args.txt)
    rows = []
    for n in sorted(ref):
        r = ref[n]
        m = mk.get(n, dict(onset=np.nan, mt=np.nan, peak=np.nan, t_peak=np.nan))
        rows.append(dict(trial=n, mk_peak_mm=m["peak"], mk_t_peak_s=m["t_peak"], mk_mt_s=m["mt"],
                         mk_fraction=m["t_peak"] / m["mt"], ref_peak_mm=r["peak"], ref_t_peak_s=r["t_peak"],
                         ref_mt_s=r["mt"], ref_fraction=r["t_peak"] / r["mt"]))
    table = pd.DataFrame(rows)
    pd.set_option("display.width", 200)
    print(table.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    if args.csv:
        table.to_csv(args.csv, index=False)
    for who in ("mk", "ref"):
        ok = table.dropna(subset=[f"{who}_peak_mm"])
        print(f"{who}: peak aperture (mm) {summary(ok[f'{who}_peak_mm'])}")
        print(f"{who}: time of peak from onset (s) {summary(ok[f'{who}_t_peak_s'])}")
        print(f"{who}: reach movement time (s) {summary(ok[f'{who}_mt_s'])}")
        print(f"{who}: time of peak / movement time {summary(ok[f'{who}_fraction'])}")
    both = table.dropna()
    diff = both["mk_peak_mm"] - both["ref_peak_mm"]
    print(f"peak aperture mk − ref (mm): median {diff.median():.3f}, max |.| {diff.abs().max():.3f} (n = {len(both)})")
    dfrac = both["mk_fraction"] - both["ref_fraction"]
    print(f"fraction mk − ref: median {dfrac.median():.3f}, max |.| {dfrac.abs().max():.3f}")


if __name__ == "__main__":
    main()
