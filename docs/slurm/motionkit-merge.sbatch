#!/bin/bash
# motionkit on a Slurm cluster, step 2 of 2: merge the shards written by the array job
# (docs/slurm/motionkit-array.sbatch) into one results file, equal to that of a single
# `motionkit run` of the same inputs and options (`motionkit merge` checks that the shards
# belong to one run and cover every trial once). Submit it with a dependency on the array,
# from the same directory:
#
#   ARRAY_JOB_ID=$(sbatch --parsable motionkit-array.sbatch /data/study/*.csv)
#   sbatch --dependency=afterok:$ARRAY_JOB_ID --kill-on-invalid-dep=yes motionkit-merge.sbatch results.h5
#
# afterok: the merge starts once every task of the array has succeeded; if one fails, the
# merge is cancelled (--kill-on-invalid-dep=yes; without it, it stays pending with reason
# DependencyNeverSatisfied). Re-run the failed task (see motionkit-array.sbatch), then submit
# the merge again with --dependency=afterok:<the re-run's job id>.
#
# Arguments: OUT.h5 (default results.h5), then options for `motionkit merge` (e.g. --force).
# Environment: MOTIONKIT (the binary, default motionkit on PATH), MOTIONKIT_SHARD_DIR (where
# the shards are, default shards).
#
#SBATCH --job-name=motionkit-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=motionkit-merge-%j.out
# Site-specific, for example:
##SBATCH --partition=batch
##SBATCH --account=myproject
set -euo pipefail

motionkit=${MOTIONKIT:-motionkit}
shard_dir=${MOTIONKIT_SHARD_DIR:-shards}
out=${1:-results.h5}
(($# > 0)) && shift

command -v "$motionkit" >/dev/null || {
  echo "motionkit-merge.sbatch: '$motionkit' not found (set MOTIONKIT to the motionkit binary)" >&2
  exit 2
}
shopt -s nullglob
shards=("$shard_dir"/shard-*.h5)
if ((${#shards[@]} == 0)); then
  echo "motionkit-merge.sbatch: no shards in $shard_dir/ (shard-*.h5)" >&2
  exit 2
fi
echo "motionkit-merge.sbatch: merging ${#shards[@]} shard(s) from $shard_dir/ into $out"
set -x
exec "$motionkit" merge "$@" "$out" "${shards[@]}"
