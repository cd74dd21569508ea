"""ISO 9241-9 effective width and throughput of the AIF-Pointing mouse logs, computed straight
from the raw JSON event logs (Klar et al. 2025; ../shared/datasets/aif_pointing_mouse_fitts/),
independently of motionkit and of datasets/convert_aif_pointing.py: the reference that
bench/RESULTS.md and tests/cli/invariants_fitts_cli_test.cpp compare motionkit against.

Per trial (target/init → the next target/hit): A = |x_target − 900| (the start target), W = 2 r,
the selection = the last `click` before target/hit (the click that acquired the target), the
start = the cursor when the target appeared (mouse_init_x), MT = target/hit − target/init
(ISO: from the trial's start, the target's appearance) and, for comparison, the first click.
Per condition (A × W, 20 trials): dx = (x_click − x_target) · sign(x_target − x_start),
Ae = mean(|x_target − x_start| + dx), We = 4.133 · SD(dx) (n − 1), IDe = log2(Ae/We + 1),
throughput = IDe / mean MT; per participant the mean over the 9 conditions ("mean of means").
Run: /usr/bin/python3 bench/aif_fitts_iso.py [USER_DATA_DIR] [--csv]"""
import json
import os
import sys

import numpy as np

DEFAULT = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "datasets", "aif_pointing_mouse_fitts",
                       "user_data")


def trials(events):
    for i, e in enumerate(events):
        if e["type"] != "target/init":
            continue
        clicks, hit = [], None
        for h in events[i + 1:]:
            if h["type"] == "click":
                clicks.append(h)
            elif h["type"] in ("target/hit", "target/init", "start/init"):
                hit = h if h["type"] == "target/hit" else None
                break
        if hit is None or not clicks:
            continue
        start = e["mouse_init_x"] if e.get("mouse_init_x") is not None else 900.0
        yield dict(A=abs(e["x"] - 900.0), W=2 * e["r"], target=e["x"], start=start, end=clicks[-1]["x"],
                   first=clicks[0]["x"], MT=hit["t"] - e["t"], first_MT=clicks[0]["t"] - e["t"])


def participant(rows, end="end", mt="MT"):
    conditions = {}
    for r in rows:
        conditions.setdefault((r["A"], r["W"]), []).append(r)
    we, tp, out = [], [], []
    for (A, W), g in sorted(conditions.items()):
        target = np.array([r["target"] for r in g])
        start = np.array([r["start"] for r in g])
        dx = (np.array([r[end] for r in g]) - target) * np.sign(target - start)
        ae = np.mean(np.abs(target - start) + dx)
        w = 4.133 * np.std(dx, ddof=1)
        ide = np.log2(ae / w + 1)
        t = np.mean([r[mt] for r in g])
        we.append(w)
        tp.append(ide / t)
        out.append((A, W, len(g), ae, w, ide, t, ide / t))
    return float(np.mean(we)), float(np.mean(tp)), out


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    source = args[0] if args else DEFAULT
    csv = "--csv" in sys.argv
    if csv:
        print("subject,We,throughput,We_first_click,throughput_first_click")
    for name in sorted(f for f in os.listdir(source) if f.endswith(".json")):
        with open(os.path.join(source, name)) as f:
            rows = list(trials(json.load(f)))
        we, tp, conditions = participant(rows)
        we1, tp1, _ = participant(rows, "first", "first_MT")
        subject = name.split("_")[0]
        if csv:
            print(f"{subject},{we:.6f},{tp:.6f},{we1:.6f},{tp1:.6f}")
        else:
            print(f"{subject}: {len(rows)} trials, We {we:.1f} px, throughput {tp:.2f} bits/s "
                  f"(first clicks: We {we1:.1f} px, throughput {tp1:.2f} bits/s)")


if __name__ == "__main__":
    main()
