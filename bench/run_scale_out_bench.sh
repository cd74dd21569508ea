#!/usr/bin/env bash
# motionkit run --shard K/N + motionkit merge against one process (docs/scale-out.md, issue 25).
# For TRIALS trials of the pipeline benchmark's kind (1,001 samples, 2-D, one reach each, in
# HDF5): one process on every core (--threads 0); N = SHARDS shards of one thread each, all at
# once; then their merge. Prints wall and CPU seconds (user + sys) of each, and the merge's CPU
# as a share of the shards' CPU. With SAMPLES the trials have that many samples instead (a
# cheap way to many trials: the merge's work grows with trials and objects, less with samples).
# Usage: bench/run_scale_out_bench.sh [TRIALS [SHARDS [SAMPLES]]]   (default: 10000 2 1001)
set -euo pipefail
cd "$(dirname "$0")/.."
trials=${1:-10000}
shards=${2:-2}
samples=${3:-1001}
bin=${MOTIONKIT:-build/bin/motionkit}
work=$(mktemp -d "${TMPDIR:-/tmp}/motionkit-scale-out.XXXXXX")
trap 'rm -rf "$work"' EXIT
# 1,001 samples at 500 Hz: 0.6 s rest, a 0.8 s reach, 0.6 s rest (as bench/run_pipeline_bench.sh).
duration=$(python3 -c "print(0.8 * ($samples - 1) / 1000)")
rest=$(python3 -c "print(0.6 * ($samples - 1) / 1000)")
"$bin" generate reach -o "$work/r.csv" --trials "$trials" --rate 500 --rest "$rest" --duration "$duration" \
  --noise-sd 0.0002 >/dev/null
"$bin" import "$work/r.csv" -o "$work/r.h5" >/dev/null 2>&1
rm "$work/r.csv"
cpu() { awk '{print $2 + $3}' "$1"; }
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores; $(date -u +%F)"
echo "$trials trials × $samples samples, $shards shards"
/usr/bin/time -f "%e %U %S" -o "$work/single.time" "$bin" run "$work/r.h5" -o "$work/single.h5" --threads 0 >/dev/null 2>&1 || true
pids=()
for k in $(seq 1 "$shards"); do
  /usr/bin/time -f "%e %U %S" -o "$work/shard$k.time" "$bin" run "$work/r.h5" --shard "$k/$shards" --threads 1 \
    -o "$work/shard$k.h5" >/dev/null 2>&1 &
  pids+=($!)
done
start=$(date +%s.%N)
for p in "${pids[@]}"; do wait "$p" || true; done
shards_wall=$(python3 -c "print(f'{$(date +%s.%N) - $start:.2f}')")
/usr/bin/time -f "%e %U %S" -o "$work/merge.time" "$bin" merge "$work/merged.h5" "$work"/shard*.h5 >/dev/null 2>&1
shard_cpu=0
for k in $(seq 1 "$shards"); do shard_cpu=$(python3 -c "print($shard_cpu + $(cpu "$work/shard$k.time"))"); done
printf 'one process:  wall %6.2f s, CPU %7.2f s\n' "$(cut -d' ' -f1 "$work/single.time")" "$(cpu "$work/single.time")"
printf '%d shards:     wall %6.2f s, CPU %7.2f s (all at once)\n' "$shards" "$shards_wall" "$shard_cpu"
printf 'merge:        wall %6.2f s, CPU %7.2f s = %.1f %% of the shards'"'"' CPU, %.2f ms per trial\n' \
  "$(cut -d' ' -f1 "$work/merge.time")" "$(cpu "$work/merge.time")" \
  "$(python3 -c "print(100 * $(cpu "$work/merge.time") / $shard_cpu)")" \
  "$(python3 -c "print(1000 * $(cut -d' ' -f1 "$work/merge.time") / $trials)")"
/usr/bin/python3 tests/support/compare_results.py --exclude '/@config' "$work/single.h5" "$work/merged.h5" >/dev/null &&
  echo "merged file equals the one-process file (tests/support/compare_results.py)" ||
  echo "MERGED FILE DIFFERS from the one-process file"
