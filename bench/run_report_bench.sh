#!/usr/bin/env bash
# motionkit report on the pipeline benchmark's results (bench/run_pipeline_bench.sh: 2-D
# trials of 1,001 samples, one 0.8 s reach each, 500 Hz, 0.2 mm noise). Budget for 10,000
# trials: the report folder ≤ 50 MB, written in ≤ 30 s wall on 2 cores (bench/RESULTS.md).
# Usage: bench/run_report_bench.sh [TRIALS [SUBJECTS]]   (default: 10000 1)
# WORK=DIR keeps the files there (and reuses DIR/out.h5 when it exists).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
ensure_packages
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --parallel "$(nproc)" --target motionkit
trials=${1:-10000}
subjects=${2:-1}
if [[ -n ${WORK:-} ]]; then
  work=$WORK
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
if [[ ! -f $work/out.h5 ]]; then
  build/bin/motionkit generate reach -o "$work/r.csv" --subjects "$subjects" --trials $((trials / subjects)) \
    --rate 500 --rest 0.6 --duration 0.8 --noise-sd 0.0002 --force >/dev/null
  build/bin/motionkit import "$work/r.csv" -o "$work/r.h5" --force >/dev/null 2>&1
  build/bin/motionkit run "$work/r.h5" -o "$work/out.h5" --threads 2 --force >/dev/null 2>&1
fi
echo "== motionkit report: $trials trials ($subjects subjects) × 1,001 samples; results file $(du -h "$work/out.h5" | cut -f1)"
/usr/bin/time -f "wall %e s, user %U s, system %S s, peak RSS %M KB" \
  build/bin/motionkit report "$work/out.h5" -o "$work/report" --force
echo "folder: $(du -sb "$work/report" | cut -f1) bytes in $(ls "$work/report" | wc -l) files"
ls -S -l "$work/report" | sed -n 2,4p
