"""A notebook-style analysis with the motionkit package: generate a small study with the
command line, read it, smooth one trial, analyse every trial on two threads, and summarise
the movements per subject with pandas.

    PYTHONPATH=build/python MOTIONKIT_BINARY=build/bin/motionkit python3 examples/python/analyse_study.py OUT_DIR
"""

import concurrent.futures
import os
import subprocess
import sys

import numpy as np
import pandas as pd

import motionkit as mk

out = sys.argv[1] if len(sys.argv) > 1 else "."
csv = os.path.join(out, "study.csv")
subprocess.run([os.environ.get("MOTIONKIT_BINARY", "motionkit"), "generate", "reach", "--trials", "6",
                "--seed", "3", "-o", csv], check=True, capture_output=True)

study = mk.read(csv)
print(study)

# One trial: derivatives to the 5th order with their posterior SDs; λ per order.
s = mk.smooth(study[0], bands=True)
peak = np.linalg.norm(s.velocity, axis=1).max()
print(f"trial {study[0].label}: peak speed {peak:.3f} {study[0].unit}/s, λ = {s.lam[1]:.1f} 1/s (velocity)")

# Every trial through the pipeline, two at a time (the library releases the GIL).
with concurrent.futures.ThreadPoolExecutor(2) as pool:
    analyses = list(pool.map(mk.analyse, study))

movements = pd.concat([a.movements.assign(subject=t.subject, trial=t.id) for t, a in zip(study, analyses)])
fits = pd.concat([a.minjerk.assign(subject=t.subject, trial=t.id) for t, a in zip(study, analyses)])
table = movements.merge(fits[["subject", "trial", "index", "T", "r2", "valid"]], on=["subject", "trial", "index"])
summary = table.groupby("subject").agg(movements=("index", "size"), duration=("duration", "mean"),
                                       T=("T", "mean"), r2=("r2", "median"))
print(summary.to_string())
assert (table["valid"] == 1).all(), "every generated reach has a valid minimum-jerk fit"
assert np.allclose(table["T"], table["duration"], rtol=0.5)
