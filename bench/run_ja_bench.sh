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
