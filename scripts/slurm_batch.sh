#!/usr/bin/env bash
# A jointkin batch on a Slurm cluster: a job array runs the shards of a setup,
# then a dependent job merges them into one file of the same layout.
#
#   scripts/slurm_batch.sh SETUP.xml SHARDS --out OUT.h5 [options] [-- SBATCH_OPTION ...]
#
#   --out OUT.h5      the merged file (required: the script never reads the XML)
#   --cpus N          cores per shard: --cpus-per-task=N and jointkin --threads N (default 1)
#   -p, --partition P / -A, --account A / -t, --time T / --mem M
#                     given to both sbatch calls; anything after -- too
#   --merge-time T, --merge-mem M
#                     the merge job's own limits (default: those of the shards)
#   --name NAME       job name of the array; the merge is NAME.merge
#                     (default jointkin-<stem of OUT.h5>)
#   --no-requeue      do not let Slurm requeue a shard (it does by default)
#   --dry-run         print the job scripts and sbatch commands, submit nothing
#
# Everything goes to one folder beside the output, OUT.slurm/: the job scripts
# (shard.sh, merge.sh), the shard files (OUT.shard-K-of-N.h5) and logs/
# (shard-K.log, merge.log; a requeued shard appends to its log).
#
# Array task K runs the user's own setup, so its relative paths stay right:
#   jointkin run SETUP.xml --shard K/N --out OUT.slurm/OUT.shard-K-of-N.h5 --threads CPUS
# Exit 3 (some subjects failed, each recorded as failed in the file) counts as
# success. A task killed midway (node failure, preemption, scontrol requeue)
# resumes when it runs again: the finished subjects of the killed attempt are
# in its shard file marked interrupted (stopped by SIGTERM) or in its
# .partial-<pid> file (killed outright). The merge waits for every task whatever its end
# (afterany) and runs jointkin merge --setup over the shard files there are:
# it names each shard that wrote no file and each subject of the setup in no
# shard file, writes those subjects as failed, and exits 3. Rerunning a shard
# (sbatch --array=K OUT.slurm/shard.sh) and then merge.sh completes the file.
# Set JOINTKIN to the jointkin executable (default: build/plugin/jointkin).
set -euo pipefail

usage() {
  sed -n '5,17p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

positional=()
common=()
merge_limits=()
out="" cpus=1 name="" requeue="--requeue" dry_run=0
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="${2:?--out needs a file}"; shift 2 ;;
    --cpus) cpus="${2:?--cpus needs a number}"; shift 2 ;;
    -p | --partition) common+=("--partition=${2:?}"); shift 2 ;;
    -A | --account) common+=("--account=${2:?}"); shift 2 ;;
    -t | --time) common+=("--time=${2:?}"); shift 2 ;;
    --mem) common+=("--mem=${2:?}"); shift 2 ;;
    --merge-time) merge_limits+=("--time=${2:?}"); shift 2 ;;
    --merge-mem) merge_limits+=("--mem=${2:?}"); shift 2 ;;
    --name) name="${2:?--name needs a name}"; shift 2 ;;
    --no-requeue) requeue="--no-requeue"; shift ;;
    --dry-run) dry_run=1; shift ;;
    --) shift; common+=("$@"); break ;;
    -h | --help) usage ;;
    -*) echo "slurm_batch: unknown option $1 (sbatch options go after --)" >&2; exit 2 ;;
    *) positional+=("$1"); shift ;;
  esac
done
[ ${#positional[@]} -eq 2 ] || usage
[ -n "$out" ] || { echo "slurm_batch: --out OUT.h5 is required" >&2; exit 2; }
[ -f "${positional[0]}" ] || { echo "slurm_batch: no setup file ${positional[0]}" >&2; exit 2; }
setup="$(realpath "${positional[0]}")"
shards="${positional[1]}"
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_batch: SHARDS '$shards' is not a positive number" >&2; exit 2; }
[[ "$cpus" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_batch: --cpus '$cpus' is not a positive number" >&2; exit 2; }

root="$(cd "$(dirname "$0")/.." && pwd)"
jointkin="$(realpath "${JOINTKIN:-$root/build/plugin/jointkin}")"
out="$(realpath -m "$out")"
stem="$(basename "${out%.h5}")"
work="${out%.h5}.slurm"
logs="$work/logs"
name="${name:-jointkin-$stem}"

# The array task: one shard, exit 3 (some subjects failed) is success.
shard_script() {
  cat <<EOF
#!/usr/bin/env bash
# Shard \$SLURM_ARRAY_TASK_ID of $shards of $(printf %q "$setup"), written by scripts/slurm_batch.sh.
k="\${SLURM_ARRAY_TASK_ID:?run me with sbatch --array}"
echo "== shard \$k of $shards: job \${SLURM_JOB_ID:-?}, attempt \$((\${SLURM_RESTART_COUNT:-0} + 1)), \$(hostname -s), \$(date -u +%FT%TZ)"
$(printf %q "$jointkin") run $(printf %q "$setup") --shard "\$k/$shards" \\
  --out $(printf %q "$work/$stem").shard-"\$k"-of-$shards.h5 --threads $cpus
status=\$?
echo "== shard \$k of $shards: jointkin exit \$status"
[ \$status -eq 3 ] && exit 0  # some subjects failed; they are recorded in the file
exit \$status
EOF
}

# The merge: the shard files there are; the setup says which subjects are missing.
merge_script() {
  cat <<EOF
#!/usr/bin/env bash
# Merge of the $shards shards of $(printf %q "$setup"), written by scripts/slurm_batch.sh.
echo "== merge: job \${SLURM_JOB_ID:-?}, \$(hostname -s), \$(date -u +%FT%TZ)"
inputs=()
for k in \$(seq 1 $shards); do
  f=$(printf %q "$work/$stem").shard-\$k-of-$shards.h5
  if [ -f "\$f" ]; then
    inputs+=("\$f")
  else
    echo "slurm_batch: shard \$k of $shards wrote no \$f (see $(printf %q "$logs")/shard-\$k.log)" >&2
  fi
done
if [ \${#inputs[@]} -eq 0 ]; then
  echo "slurm_batch: no shard wrote its file; nothing to merge" >&2
  exit 1
fi
exec $(printf %q "$jointkin") merge --setup $(printf %q "$setup") -o $(printf %q "$out") "\${inputs[@]}"
EOF
}

array_cmd=(sbatch --parsable --job-name="$name" --array=1-"$shards" --cpus-per-task="$cpus"
  "$requeue" --open-mode=append --output="$logs/shard-%a.log" "${common[@]}" "$work/shard.sh")
merge_cmd=(sbatch --parsable --job-name="$name.merge" --dependency=afterany:ARRAY_JOB_ID
  --open-mode=append --output="$logs/merge.log" "${common[@]}" "${merge_limits[@]}"
  "$work/merge.sh")

if [ $dry_run -eq 1 ]; then
  echo "# would write $work/shard.sh:"
  shard_script | sed 's/^/#   /'
  echo "# would write $work/merge.sh:"
  merge_script | sed 's/^/#   /'
  echo "mkdir -p $(printf %q "$logs")"
  printf '%q ' "${array_cmd[@]}"
  echo
  printf '%q ' "${merge_cmd[@]}"
  echo
  exit 0
fi

mkdir -p "$logs"
shard_script >"$work/shard.sh"
merge_script >"$work/merge.sh"
chmod +x "$work/shard.sh" "$work/merge.sh"
array="$("${array_cmd[@]}")"
array="${array%%;*}"  # --parsable may add ";cluster"
merge_cmd=("${merge_cmd[@]/ARRAY_JOB_ID/$array}")
merge="$("${merge_cmd[@]}")"
merge="${merge%%;*}"
echo "submitted $name: shards job $array (array 1-$shards), merge job $merge -> $out"
echo "logs and shard files in $work (follow: squeue -n $name,$name.merge; tail $logs/merge.log)"
