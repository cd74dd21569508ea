#!/usr/bin/env bash
# Slurm.ArrayJobEqualsSingleRun: the documented Slurm job scripts on a real single-node Slurm.
#
#   tests/slurm/slurm_array_test.sh MOTIONKIT_BIN
#
# Starts a throw-away Slurm (scripts/slurm-cluster, in a temporary directory; stopped on exit),
# generates demo data (3 subjects x 8 trials), makes the single-process run, submits
# docs/slurm/motionkit-array.sbatch as an array of 4 tasks and docs/slurm/motionkit-merge.sbatch
# with --dependency=afterok on it, waits for both and compares the merged file with the single
# run (tests/slurm/compare_results.py). Then the fault: shard 2 deleted, its task re-run alone
# (sbatch --array=2, MOTIONKIT_SHARDS=4), merged again, compared again (and the re-run shard
# with the first one).
#
# Exit 0 only if everything is equal; 1 with the reason otherwise, including when Slurm cannot
# start (never skipped). Must run as root (slurmd). MOTIONKIT_SLURM_TEST_KEEP=1 keeps the
# temporary directory; MOTIONKIT_SLURM_TEST_TIMEOUT (s, default 240) bounds each of the two waits.
set -euo pipefail

if (($# != 1)); then
  echo "usage: $0 MOTIONKIT_BIN" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd -P)
root=$(cd "$here/../.." && pwd -P)
motionkit=$(cd "$(dirname "$1")" && pwd -P)/$(basename "$1")
python=/usr/bin/python3
compare=$root/tests/support/compare_results.py
array_sbatch=$root/docs/slurm/motionkit-array.sbatch
merge_sbatch=$root/docs/slurm/motionkit-merge.sbatch
wait_timeout=${MOTIONKIT_SLURM_TEST_TIMEOUT:-240}

step() { echo "== $*"; }
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
[[ -x $motionkit ]] || fail "motionkit binary '$1' is not executable"

tmp=$(mktemp -d /tmp/motionkit-slurm-test.XXXXXX)
chmod 0755 "$tmp" # munged: every directory above its socket searchable by all
cluster=$tmp/cluster
work=$tmp/work
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  "$root/scripts/slurm-cluster" stop "$cluster" || echo "warning: scripts/slurm-cluster stop $cluster failed" >&2
  if [[ ${MOTIONKIT_SLURM_TEST_KEEP:-0} == 1 ]]; then
    echo "kept $tmp" >&2
  else
    rm -rf "$tmp"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
# A test killed outright (SIGKILL, e.g. by ctest at its TIMEOUT) runs no trap: a watchdog
# outside the test's process tree (started from a subshell that exits at once, so that it is
# not among the children ctest kills) stops the cluster once this shell is gone.
test_pid=$$
# shellcheck disable=SC2016 # the watchdog's own positional parameters
(setsid bash -c 'while kill -0 "$1" 2>/dev/null; do sleep 2; done
  "$2/scripts/slurm-cluster" stop "$3"
  [[ $4 == 1 ]] || rm -rf "$5"' watchdog "$test_pid" "$root" "$cluster" "${MOTIONKIT_SLURM_TEST_KEEP:-0}" "$tmp" \
  </dev/null >/dev/null 2>&1 &)

step "start a single-node Slurm in $cluster"
env_lines=$("$root/scripts/slurm-cluster" start "$cluster") ||
  fail "Slurm cannot start on this machine (scripts/slurm-cluster start; its reason is above)"
eval "$env_lines"
echo "$env_lines"
sinfo

# job_states ID: the state of the job, or of every task of an array job, one per line.
job_states() {
  scontrol show job -o "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'
}

# wait_jobs ID...: waits until every job (every task of an array) has ended; fails unless all
# COMPLETED, printing the jobs' records and the output files under $work.
wait_jobs() {
  local t0=$SECONDS id states pending
  while :; do
    pending=0
    for id in "$@"; do
      states=$(job_states "$id")
      [[ -n $states ]] || { scontrol show job "$id" >&2 || true; fail "Slurm does not know job $id"; }
      if grep -qvE '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|PREEMPTED|BOOT_FAIL|DEADLINE)$' <<<"$states"; then
        pending=1
      fi
    done
    ((pending)) || break
    if ((SECONDS - t0 > wait_timeout)); then
      squeue -a >&2 || true
      show_outputs
      fail "jobs $* have not ended after $wait_timeout s"
    fi
    sleep 1
  done
  local bad=0
  for id in "$@"; do
    states=$(job_states "$id")
    if grep -qv '^COMPLETED$' <<<"$states"; then
      bad=1
      echo "job $id:" >&2
      scontrol show job -o "$id" | sed -n 's/^\(JobId=[^ ]*\).*\(JobState=[^ ]*\) \(Reason=[^ ]*\).*\(ExitCode=[^ ]*\).*/  \1 \2 \3 \4/p' >&2
    fi
  done
  if ((bad)); then
    show_outputs
    fail "job(s) $* did not all complete"
  fi
  echo "jobs $* completed after $((SECONDS - t0)) s"
}

show_outputs() {
  local f
  for f in "$work"/motionkit-*.out; do
    [[ -e $f ]] || continue
    echo "---- $f" >&2
    tail -n 30 "$f" >&2
  done
}

mkdir -p "$work/single"
cd "$work"
step "demo data and the single-process run"
"$motionkit" generate reach --subjects 3 --trials 8 --seed 1 -o "$work/data.csv" >/dev/null
# The results record the inputs and the output as given (root attribute config): the single
# run writes the same relative name, results.h5, from its own directory, with the absolute
# input path the array tasks get too.
(cd "$work/single" && "$motionkit" run "$work/data.csv" -o results.h5 >run.log 2>&1) || {
  cat "$work/single/run.log" >&2
  fail "motionkit run (single process) failed"
}

export MOTIONKIT=$motionkit MOTIONKIT_SHARD_DIR=shards
step "submit $array_sbatch (4 tasks) and $merge_sbatch after it"
# 1 CPU per task: two tasks at once on a 2-CPU test machine (the script asks for 2).
array_id=$(sbatch --parsable --array=1-4 --cpus-per-task=1 "$array_sbatch" "$work/data.csv")
array_id=${array_id%%;*}
merge_id=$(sbatch --parsable --dependency=afterok:"$array_id" --kill-on-invalid-dep=yes "$merge_sbatch" results.h5)
merge_id=${merge_id%%;*}
echo "array job $array_id, merge job $merge_id"
squeue -a
wait_jobs "$array_id" "$merge_id"
ls -l shards results.h5

step "compare the merged file with the single run"
"$python" "$compare" "$work/single/results.h5" results.h5 || fail "the merged file differs from the single run"

step "fault: shard 2 lost; its task re-run alone (sbatch --array=2), merged again"
mv shards/shard-2.h5 "$tmp/shard-2.first.h5"
mv results.h5 "$tmp/results.first.h5"
rerun_id=$(MOTIONKIT_SHARDS=4 sbatch --parsable --array=2 --cpus-per-task=1 "$array_sbatch" "$work/data.csv")
rerun_id=${rerun_id%%;*}
merge2_id=$(sbatch --parsable --dependency=afterok:"$rerun_id" --kill-on-invalid-dep=yes "$merge_sbatch" results.h5)
merge2_id=${merge2_id%%;*}
echo "re-run job $rerun_id, merge job $merge2_id"
wait_jobs "$rerun_id" "$merge2_id"
"$python" "$compare" "$tmp/shard-2.first.h5" shards/shard-2.h5 || fail "the re-run shard 2 differs from the first one"
"$python" "$compare" "$work/single/results.h5" results.h5 || fail "the merge after the re-run differs from the single run"

step "PASS: the Slurm array + merge equals the single-process run, also after re-running task 2"
