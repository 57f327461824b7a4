#!/usr/bin/env bash
# A jointkin batch on a Slurm cluster: a job array runs the shards, then a
# dependent job merges them into one file of the same layout.
#
#   scripts/slurm_batch.sh SETUP.xml SHARDS [JOBS_PER_SHARD]
#
# Each array task K runs the user's own setup, `jointkin run SETUP.xml --shard
# K/SHARDS --out <output>.shard-K-of-SHARDS.h5` (no copy of the XML, so its
# relative paths stay right); the merge job runs `jointkin merge`. A shard that
# is killed (time limit, node failure) resumes where it stopped when the array
# task is requeued: finished subjects are kept in its .partial-<pid> file.
# Set JOINTKIN to the jointkin executable (default: build/plugin/jointkin).
set -euo pipefail
setup="$(realpath "$1")"
shards="${2:?number of shards}"
jobs="${3:-${SLURM_CPUS_PER_TASK:-1}}"
root="$(cd "$(dirname "$0")/.." && pwd)"
jointkin="${JOINTKIN:-$root/build/plugin/jointkin}"
out="$(sed -n 's/.*<Output[^>]*path="\([^"]*\)".*/\1/p' "$setup" | head -n 1)"
[ -n "$out" ] || { echo "slurm_batch: no <Output path=...> in $setup" >&2; exit 2; }
case "$out" in /*) ;; *) out="$(dirname "$setup")/$out" ;; esac
stem="${out%.h5}"
work="$(dirname "$setup")/.slurm_$(basename "$setup" .xml)"
mkdir -p "$work"
array=$(sbatch --parsable --array=1-"$shards" --cpus-per-task="$jobs" --requeue \
  --job-name=jointkin-shard --output="$work/shard_%a.log" \
  --wrap="\"$jointkin\" run \"$setup\" --out \"$stem.shard-\${SLURM_ARRAY_TASK_ID}-of-$shards.h5\" --jobs $jobs --shard \${SLURM_ARRAY_TASK_ID}/$shards --quiet; s=\$?; [ \$s -eq 0 ] || [ \$s -eq 3 ]")
inputs=""
for k in $(seq 1 "$shards"); do inputs="$inputs \"$stem.shard-$k-of-$shards.h5\""; done
merge=$(sbatch --parsable --dependency=afterok:"$array" --job-name=jointkin-merge \
  --output="$work/merge.log" --wrap="\"$jointkin\" merge -o \"$out\" $inputs")
echo "submitted shards $array (1-$shards) and merge $merge -> $out"
