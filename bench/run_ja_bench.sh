#!/usr/bin/env bash
# JA smoother speed against the SciPy peers, in one run on one machine (bench/RESULTS.md).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
MOTIONKIT_PACKAGES+=(python3-scipy)
ensure_packages
build_tree build Release -DMOTIONKIT_BUILD_BENCH=ON
/usr/bin/python3 bench/peer_smoothing.py
build/bin/motionkit_ja_bench --benchmark_min_time=1
# Fixed λ against filtfilt, alternated round by round (the VM drifts within minutes).
/usr/bin/python3 bench/alternate_fixed.py build/bin/motionkit_ja_bench 5
# End to end: one trial of 10^6 × 2 in a motionkit HDF5 file.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
build/bin/motionkit generate sines -o "$work/big.csv" --rate 1000 --duration 999.999 --noise-sd 0.001 >/dev/null
build/bin/motionkit import "$work/big.csv" -o "$work/big.h5" >/dev/null 2>&1
MOTIONKIT_PACKAGES+=(hyperfine)
ensure_packages
hyperfine --warmup 1 --runs 3 \
  -n "motionkit denoise --lambda 25" "build/bin/motionkit denoise $work/big.h5 -o $work/mk.h5 --lambda 25 --force" \
  -n "h5py + filtfilt + 5 gradients" "/usr/bin/python3 bench/peer_denoise.py $work/big.h5 $work/peer.h5"
