#!/usr/bin/env bash
# Per-movement fit speed against the SciPy peer, and the segmentation/fit accuracy targets on
# held-out recordings, in one run on one machine (bench/RESULTS.md).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
MOTIONKIT_PACKAGES+=(python3-scipy)
ensure_packages
build_tree build Release -DMOTIONKIT_BUILD_BENCH=ON
build/bin/motionkit_fit_bench
/usr/bin/python3 bench/peer_fit.py
build/bin/motionkit_fit_targets 50 9001
