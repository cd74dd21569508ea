#!/usr/bin/env bash
# Import speed against a Python peer, in one run on one machine: motionkit import vs
# bench/peer_import.py (pandas.read_csv + h5py) on the same 10^6-sample 2-D CSV, timed with
# hyperfine; then the Google Benchmark program for the reader and writer internals.
# Needs python3-pandas, python3-h5py and hyperfine (installed when missing).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
MOTIONKIT_PACKAGES+=(python3-pandas hyperfine)
ensure_packages
build_tree build Release -DMOTIONKIT_BUILD_BENCH=ON
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
build/bin/motionkit generate sines -o "$work/big.csv" --rate 1000 --duration 999.999 --noise-sd 0.001 >/dev/null
echo "input: $(wc -l <"$work/big.csv") lines, $(du -h "$work/big.csv" | cut -f1)"
hyperfine --warmup 1 --runs 5 --export-markdown "$work/import.md" \
  -n "motionkit import" "build/bin/motionkit import $work/big.csv -o $work/mk.h5 --force" \
  -n "pandas + h5py" "/usr/bin/python3 bench/peer_import.py $work/big.csv $work/peer.h5"
cat "$work/import.md"
build/bin/motionkit_io_bench --benchmark_min_time=0.5
