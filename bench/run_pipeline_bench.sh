#!/usr/bin/env bash
# The whole pipeline at scale (issue target: 10,000 trials of 1,000 samples, 2-D, one reach
# each, in ≤ 60 s on 2 cores with peak RSS ≤ 1 GB, not growing with the trial count).
# Usage: bench/run_pipeline_bench.sh [TRIALS...]   (default: 1000 10000)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
ensure_packages
build_tree build Release -DMOTIONKIT_BUILD_BENCH=ON
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for n in "${@:-1000 3000 10000}"; do
  for trials in $n; do
    # 2.0 s at 500 Hz = 1,001 samples per trial: 0.6 s rest, a 0.8 s reach, 0.6 s rest.
    build/bin/motionkit generate reach -o "$work/r$trials.csv" --trials "$trials" --rate 500 --rest 0.6 \
      --duration 0.8 --noise-sd 0.0002 --force >/dev/null
    build/bin/motionkit import "$work/r$trials.csv" -o "$work/r$trials.h5" --force >/dev/null 2>&1
    echo "== $trials trials × 1,001 samples, motionkit run (2 threads), input already in HDF5"
    /usr/bin/time -f "wall %e s, peak RSS %M KB" build/bin/motionkit run "$work/r$trials.h5" \
      -o "$work/out$trials.h5" --threads 2 --force 2>&1 | tail -3
  done
done
