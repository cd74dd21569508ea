#!/bin/bash
# motionkit on a Slurm cluster, step 1 of 2: an array job, each task computes one shard of
# the trials (`motionkit run --shard K/N`); step 2, docs/slurm/motionkit-merge.sbatch, merges
# the shards into one results file equal to that of a single `motionkit run`.
# Copy both scripts, adapt the #SBATCH lines to your site (partition, account, time), and
# submit from the directory the shards should go to:
#
#   ARRAY_JOB_ID=$(sbatch --parsable motionkit-array.sbatch /data/study/*.csv --trials /data/study/trials.csv)
#   sbatch --dependency=afterok:$ARRAY_JOB_ID --kill-on-invalid-dep=yes motionkit-merge.sbatch results.h5
#
# Everything after the script's name is passed to `motionkit run` (inputs and run options,
# the same for every task; not -o, which this script sets): `--shard auto` takes K and N from
# the array (K = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1, N = SLURM_ARRAY_TASK_COUNT),
# so `--array=1-N` (on the command line or below) chooses the number of shards. Task K writes
# ${MOTIONKIT_SHARD_DIR:-shards}/shard-K.h5 and its log to motionkit-<array job>_K.out.
# Use absolute input paths: the inputs are recorded in the results (root attribute config).
#
# Environment (sbatch passes the submitting shell's environment to the tasks):
#   MOTIONKIT            the motionkit binary (default: motionkit on PATH)
#   MOTIONKIT_SHARD_DIR  where the shards go (default: shards, relative to the submit directory)
#   MOTIONKIT_SHARDS     N, the number of shards of the array: needed only to re-run some of
#                        its tasks (below), where --shard auto would count the re-run's tasks
#
# A task that failed (or was killed: time limit, node failure, preemption):
#   - re-run that task alone; give the array's size, since the re-run is an array of 1 task:
#       MOTIONKIT_SHARDS=4 sbatch --array=3 motionkit-array.sbatch SAME ARGUMENTS AS BEFORE
#     then submit the merge again. Without MOTIONKIT_SHARDS a re-run whose task ids do not
#     start at 1 is refused (its shard would be numbered 1 of 1).
#     Or, while Slurm still knows the array (MinJobAge), `scontrol requeue ARRAY_JOB_ID_3`
#     re-runs task 3 with the array's own numbering.
#   - a task interrupted in the middle kept its complete part files (SHARD.h5.parts/, see
#     `motionkit run --resume` in docs/cli.md); its re-run resumes from them (--resume is added
#     when they are there), so only the missing trials are computed again.
#   - a shard that is already complete is kept and its task exits 0 at once (set
#     MOTIONKIT_FORCE=1 to recompute it), so re-submitting the whole array re-runs only the
#     tasks that did not finish.
#
#SBATCH --job-name=motionkit
#SBATCH --array=1-4
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=motionkit-%A_%a.out
# Requeue a task Slurm stopped (node failure, preemption); it resumes from its parts:
#SBATCH --requeue
#SBATCH --open-mode=append
# Site-specific, for example:
##SBATCH --partition=batch
##SBATCH --account=myproject
##SBATCH --mem-per-cpu=2G
set -euo pipefail

motionkit=${MOTIONKIT:-motionkit}
shard_dir=${MOTIONKIT_SHARD_DIR:-shards}

if [[ -z ${SLURM_ARRAY_TASK_ID:-} ]]; then
  echo "motionkit-array.sbatch: not an array task (submit it with sbatch --array=1-N)" >&2
  exit 2
fi
command -v "$motionkit" >/dev/null || {
  echo "motionkit-array.sbatch: '$motionkit' not found (set MOTIONKIT to the motionkit binary)" >&2
  exit 2
}

if [[ -n ${MOTIONKIT_SHARDS:-} ]]; then
  # A re-run of tasks of an array of MOTIONKIT_SHARDS tasks: the shard is the task id.
  if ! [[ $MOTIONKIT_SHARDS =~ ^[1-9][0-9]*$ ]] || ((SLURM_ARRAY_TASK_ID < 1 || SLURM_ARRAY_TASK_ID > MOTIONKIT_SHARDS)); then
    echo "motionkit-array.sbatch: task $SLURM_ARRAY_TASK_ID is not a shard of MOTIONKIT_SHARDS=$MOTIONKIT_SHARDS" >&2
    exit 2
  fi
  shard=$SLURM_ARRAY_TASK_ID/$MOTIONKIT_SHARDS
elif ((${SLURM_ARRAY_TASK_MIN:-0} != 1 || ${SLURM_ARRAY_TASK_MAX:-0} != ${SLURM_ARRAY_TASK_COUNT:-0})); then
  # --shard auto numbers the shards 1..COUNT from SLURM_ARRAY_TASK_MIN: with --array=3 that
  # would be shard 1 of 1 (every trial), with --array=1,3 task 3 would be shard 3 of 2.
  echo "motionkit-array.sbatch: the array's task ids are ${SLURM_ARRAY_TASK_MIN:-?}..${SLURM_ARRAY_TASK_MAX:-?}" \
    "(${SLURM_ARRAY_TASK_COUNT:-?} tasks), not 1..N: to re-run tasks of an array of N shards set" \
    "MOTIONKIT_SHARDS=N (e.g. MOTIONKIT_SHARDS=4 sbatch --array=3 motionkit-array.sbatch ...)" >&2
  exit 2
else
  shard=auto
fi

out=$shard_dir/shard-$SLURM_ARRAY_TASK_ID.h5
mkdir -p "$shard_dir"

args=()
if [[ -e $out.parts/run.manifest ]]; then
  echo "motionkit-array.sbatch: $out.parts holds an interrupted run: resuming it"
  args+=(--resume)
elif [[ -e $out ]]; then
  if [[ ${MOTIONKIT_FORCE:-0} == 1 ]]; then
    args+=(--force)
  else
    echo "motionkit-array.sbatch: $out is complete: kept (MOTIONKIT_FORCE=1 recomputes it)"
    exit 0
  fi
fi
# The CPUs Slurm gave the task, unless the arguments say --threads (motionkit's default, 0,
# is every core of the node).
threads=(--threads "${SLURM_CPUS_PER_TASK:-1}")
for a in "$@"; do
  [[ $a == --threads || $a == --threads=* ]] && threads=()
done

echo "motionkit-array.sbatch: task $SLURM_ARRAY_TASK_ID of array job ${SLURM_ARRAY_JOB_ID:-?}" \
  "on $(hostname -s), shard $shard, ${SLURM_CPUS_PER_TASK:-1} CPU(s) -> $out"
set -x
code=0
"$motionkit" run "$@" --shard "$shard" "${threads[@]}" "${args[@]}" -o "$out" || code=$?
set +x
# Exit 2 with the shard written: some trials failed a stage or could not be read. They are
# listed in the merged file's /summary/failures, as a single run lists them; the task
# succeeded, so that the merge (afterok) runs.
if ((code == 2)) && [[ -e $out && ! -e $out.parts ]]; then
  echo "motionkit-array.sbatch: $out is complete; some trials failed (the merge lists them in /summary/failures)"
  exit 0
fi
exit "$code"
