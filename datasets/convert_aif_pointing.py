#!/usr/bin/env python3
"""Converts the AIF-Pointing mouse logs (../shared/datasets/aif_pointing_mouse_fitts/, Klar et
al. 2025; provenance in datasets/README.md) to a tidy CSV and a trial sheet for motionkit.

A trial runs from a `target/init` event (the target appears; the cursor rests on the start
target at x = 900 px) to the next `target/hit` (the click that acquires it), plus 0.1 s after
the click. 1-D task: only the cursor's x is kept. Trial sheet columns: target_width = 2 r,
amplitude = |x_target - 900|, target_x, condition (D<amplitude>_W<width>), hit_t (the click,
s after the trial's start), start_x (the cursor when the target appeared: the click on the start
target), end_x (the click that acquired the target: the selection ISO 9241-9 projects), hit = 1
(the task ends every trial with a hit), clicks (the trial's clicks, misses included), first_x,
first_t and first_hit (the first click of the trial, for an analysis of first selections), all
in px and s. Clicks are the log's `click` events; the acquiring one is the last before
`target/hit` (which follows it by about 1 ms).

Usage: convert_aif_pointing.py USER_DATA_DIR OUT.csv
Writes OUT.csv (subject, trial, t, x), OUT.trials.csv and OUT.dropped.csv (subject, trial,
reason) and prints a summary. Standard library only."""
import csv
import json
import os
import sys

START_X = 900.0
AFTER_CLICK = 0.1  # s of cursor samples kept after the click
MIN_SAMPLES = 10


def trials_of(events):
    """Yields (index, init event, hit event or None, cursor samples [(t, x)], clicks)."""
    moves = [(e["t"], e["x"]) for e in events if e["type"] == "mousemove"]
    n = 0
    for i, e in enumerate(events):
        if e["type"] != "target/init":
            continue
        n += 1
        hit, clicks = None, []
        for h in events[i + 1:]:
            if h["type"] == "click":
                clicks.append(h)
            elif h["type"] in ("target/hit", "target/init", "start/init"):
                hit = h if h["type"] == "target/hit" else None
                break
        stop = (hit["t"] if hit else e["t"]) + AFTER_CLICK
        samples = [(e["t"], e["mouse_init_x"])] if e.get("mouse_init_x") is not None else []
        samples += [(t, x) for t, x in moves if e["t"] < t <= stop]
        yield n, e, hit, samples, clicks


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: convert_aif_pointing.py USER_DATA_DIR OUT.csv")
    source, out = sys.argv[1], sys.argv[2]
    base = out[:-4] if out.endswith(".csv") else out
    files = sorted(f for f in os.listdir(source) if f.endswith(".json"))
    if not files:
        sys.exit(f"error: {source}: no .json logs")
    kept = dropped = 0
    with open(out, "w", newline="") as data, open(base + ".trials.csv", "w", newline="") as sheet, \
            open(base + ".dropped.csv", "w", newline="") as gone:
        d, s, g = csv.writer(data), csv.writer(sheet), csv.writer(gone)
        d.writerow(["subject", "trial", "t", "x"])
        s.writerow(["subject", "trial", "target_width", "amplitude", "target_x", "condition", "hit_t", "start_x",
                    "end_x", "hit", "clicks", "first_x", "first_t", "first_hit"])
        g.writerow(["subject", "trial", "reason"])
        for name in files:
            subject = name.split("_")[0]
            with open(os.path.join(source, name)) as f:
                events = json.load(f)
            for n, init, hit, samples, clicks in trials_of(events):
                trial = f"{n:03d}"
                if hit is None or not clicks:
                    g.writerow([subject, trial, "no target/hit before the next target" if hit is None
                                else "no click before the target/hit"])
                    dropped += 1
                    continue
                # Browser events can share a timestamp: keep the last position of each time.
                unique = {}
                for t, x in samples:
                    unique[t] = x
                times = sorted(unique)
                if len(times) < MIN_SAMPLES:
                    g.writerow([subject, trial, f"{len(times)} cursor samples (< {MIN_SAMPLES})"])
                    dropped += 1
                    continue
                t0 = init["t"]
                for t in times:
                    d.writerow([subject, trial, f"{t - t0:.4f}", f"{unique[t]:g}"])
                width = 2 * init["r"]
                amplitude = abs(init["x"] - START_X)
                first, last = clicks[0], clicks[-1]
                first_hit = int(abs(first["x"] - init["x"]) <= init["r"])
                s.writerow([subject, trial, f"{width:g}", f"{amplitude:g}", f"{init['x']:g}",
                            f"D{amplitude:g}_W{width:g}", f"{hit['t'] - t0:.4f}", f"{init.get('mouse_init_x') if init.get('mouse_init_x') is not None else START_X:g}",
                            f"{last['x']:g}", 1, len(clicks), f"{first['x']:g}", f"{first['t'] - t0:.4f}", first_hit])
                kept += 1
    print(f"wrote {out}: {kept} trials from {len(files)} logs; {base}.trials.csv; "
          f"{dropped} dropped (reasons in {base}.dropped.csv)")


if __name__ == "__main__":
    main()
