# Shared by scripts/demo and scripts/test: install the Debian packages motionkit needs (when
# missing) and configure + build a CMake tree. Source it; do not run it.

MOTIONKIT_PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libceres-dev libboost-program-options-dev libhdf5-dev libmatio-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-h5py python3-numpy python3-pandas
  python3-dev pybind11-dev
  libopenmpi-dev openmpi-bin
)

# The test suite also renders the report in a browser, compares SPARC with an independent
# SciPy computation (bench/sparc_reference.py), runs the Python package's tests (pytest; the
# example notebook with nbclient and ipykernel) and the Slurm job scripts on a single-node
# Slurm (tests/slurm, scripts/slurm-cluster: slurm-wlm with munge).
MOTIONKIT_TEST_PACKAGES=(chromium python3-scipy python3-pytest python3-nbclient python3-nbformat python3-ipykernel slurm-wlm munge)

# scripts/fuzz: clang 14 and its runtimes (libclang_rt.fuzzer and the sanitizers are in
# libclang-rt-14-dev; libfuzzer-14-dev adds libFuzzer as a library, which the harnesses do not
# need but the issue names).
MOTIONKIT_FUZZ_PACKAGES=(clang libclang-rt-14-dev libfuzzer-14-dev ccache)

# ensure_packages [extra packages...]
ensure_packages() {
  local missing=()
  for p in "${MOTIONKIT_PACKAGES[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]} == 0)) && return 0
  echo "installing Debian packages: ${missing[*]}" >&2
  local sudo=()
  [[ $(id -u) -ne 0 ]] && sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

# The official BIDS validator, for the test that validates motionkit export --bids
# (tests/cli/bids_cli_test.cpp): the legacy 1.x command line from the npm registry (1.15.0 needs
# Node ≥ 18; Debian 12's nodejs is 18.20), installed under MOTIONKIT_BIDS_VALIDATOR_PREFIX.
MOTIONKIT_BIDS_VALIDATOR_VERSION=1.15.0
MOTIONKIT_BIDS_PACKAGES=(nodejs npm)
MOTIONKIT_BIDS_VALIDATOR_PREFIX=${MOTIONKIT_BIDS_VALIDATOR_PREFIX:-/opt/bids-validator}

# ensure_bids_validator: installs Node (Debian's nodejs and npm, when no node/npm is there: a
# Node from elsewhere carries its own npm, and conflicts with Debian's npm package) and the
# validator when missing, and exports MOTIONKIT_BIDS_VALIDATOR, the path the test runs.
ensure_bids_validator() {
  local bin="$MOTIONKIT_BIDS_VALIDATOR_PREFIX/node_modules/.bin/bids-validator"
  if [[ ! -x $bin || $("$bin" --version 2>/dev/null) != "$MOTIONKIT_BIDS_VALIDATOR_VERSION" ]]; then
    if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
      ensure_packages "${MOTIONKIT_BIDS_PACKAGES[@]}"
    fi
    local sudo=()
    [[ $(id -u) -ne 0 ]] && sudo=(sudo)
    echo "installing bids-validator@$MOTIONKIT_BIDS_VALIDATOR_VERSION into $MOTIONKIT_BIDS_VALIDATOR_PREFIX" >&2
    "${sudo[@]}" npm install --prefix "$MOTIONKIT_BIDS_VALIDATOR_PREFIX" --no-audit --no-fund --loglevel=error \
      "bids-validator@$MOTIONKIT_BIDS_VALIDATOR_VERSION" >&2
  fi
  "$bin" --version >/dev/null
  export MOTIONKIT_BIDS_VALIDATOR=$bin
}

# build_tree DIR BUILD_TYPE [cmake -D options...]
build_tree() {
  local dir=$1 type=$2
  shift 2
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE="$type" "$@" >/dev/null
  cmake --build "$dir" --parallel "$(nproc)"
}
