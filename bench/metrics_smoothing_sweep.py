"""SPARC and LDLJ against the smoothing behind them (issue 18 item 5, docs/invariants.md).

Generates minimum-jerk reaches (`motionkit generate reach`, 200 Hz, 8–32 cm, 0.3–0.8 s) at
several noise levels, runs `motionkit invariants` with each `--metrics-smoothing` choice, and
prints per choice and noise level the median SPARC and LDLJ and the median |error| against the
same metrics of the true speed (the generator's exact velocity at the samples of the same
window, the authors' algorithm re-implemented here).

    /usr/bin/python3 bench/metrics_smoothing_sweep.py build/bin/motionkit [--trials 12]
"""
import argparse
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sparc_reference import log_dimensionless_jerk, spectral_arc_length  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("motionkit")
    p.add_argument("--trials", type=int, default=12)
    p.add_argument("--choices", default="ja:auto,ja:10,butterworth:10,trial")
    args = p.parse_args()
    motionkit = os.path.abspath(args.motionkit)
    choices = args.choices.split(",")
    print("| noise SD | smoothing | median SPARC | median \\|SPARC err\\| | median LDLJ | median \\|LDLJ err\\| |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for noise in (0.0, 0.0001, 0.0003, 0.001):
            subprocess.run([motionkit, "generate", "reach", "-o", "r.csv", "--trials", str(args.trials), "--seed", "7",
                            "--noise-sd", str(noise), "--force"], cwd=tmp, check=True, stdout=subprocess.DEVNULL)
            truth = h5py.File(os.path.join(tmp, "r.truth.h5"), "r")
            for choice in choices:
                subprocess.run([motionkit, "invariants", "r.csv", "-o", "i.h5", "--force", "--metrics-smoothing", choice],
                               cwd=tmp, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                sp, ld, sp_err, ld_err = [], [], [], []
                with h5py.File(os.path.join(tmp, "i.h5"), "r") as f:
                    for name, trial in f["subjects/S01/trials"].items():
                        row = trial["invariants"][()][0]
                        t = truth["subjects/S01/trials/%s/t" % name][()]
                        v = np.linalg.norm(truth["subjects/S01/trials/%s/truth/velocity" % name][()], axis=1)
                        inside = (t >= row["start_t"]) & (t <= row["start_t"] + row["T_measured"])
                        fs = 1.0 / np.median(np.diff(t))
                        sp.append(row["sparc"])
                        ld.append(row["ldlj"])
                        sp_err.append(abs(row["sparc"] - spectral_arc_length(v[inside], fs)))
                        ld_err.append(abs(row["ldlj"] - log_dimensionless_jerk(v[inside], fs)))
                print("| %g mm | %s | %.3f | %.3f | %.2f | %.2f |" % (noise * 1000, choice, np.median(sp), np.median(sp_err),
                                                                    np.median(ld), np.median(ld_err)))


if __name__ == "__main__":
    main()
