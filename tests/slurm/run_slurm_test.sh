#!/usr/bin/env bash
# scripts/slurm_batch.sh on a real one-node Slurm (slurm_cluster.sh), as ctest
# 'slurm' runs it:
#   run_slurm_test.sh --cli JOINTKIN --source REPO --work DIR
# 1. the example batch in 3 shards: the merged file equals a plain `jointkin
#    run` dataset by dataset; the logs are in the folder the script names;
#    --dry-run printed the sbatch commands and submitted nothing;
# 2. the same with array task 2 requeued (scontrol requeue) while jointkin is
#    midway: the task runs a second time, resumes, and the merge equals the
#    plain run again;
# 3. shard 1 crashes: the merge still runs (afterany), names the shard and its
#    two subjects, writes them as failed and exits 3; the rest equals the plain
#    run; `jointkin run SETUP --out MERGED` then computes just those two and
#    the file equals the plain run.
# Exit 77 (ctest: skipped) where Slurm cannot start: not root, no slurm-wlm or
# munge. The daemons are stopped by their pid files on every exit.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
source "$here/slurm_cluster.sh"

while [ $# -gt 0 ]; do
  case "$1" in
    --cli) cli="$(realpath "$2")"; shift 2 ;;
    --source) source="$(realpath "$2")"; shift 2 ;;
    --work) work="$(realpath -m "$2")"; shift 2 ;;
    *) echo "usage: $0 --cli JOINTKIN --source REPO --work DIR" >&2; exit 2 ;;
  esac
done
setup="$source/config/example_batch.xml"
python=/usr/bin/python3

fail() {
  echo "slurm test: FAIL: $*"
  exit 1
}

# The cluster lives in a short /tmp path (the munge socket name is limited).
slurm_sweep /tmp/jointkin-slurm.
cluster="$(mktemp -d /tmp/jointkin-slurm.XXXXXX)"
cleanup() {
  slurm_down "$cluster"
  rm -rf "$cluster"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

start=$SECONDS
slurm_up "$cluster"
status=$?
if [ $status -eq 77 ]; then
  echo "SKIPPED: cannot start a one-node Slurm here (see above)"
  exit 77
fi
[ $status -eq 0 ] || fail "slurm_up exit $status"
echo "slurm test: one-node Slurm up in $((SECONDS - start)) s ($(sinfo -h -N -o '%N %c CPUs %t'))"

rm -rf "$work"
mkdir -p "$work"
"$cli" run "$setup" --out "$work/plain.h5" --quiet || fail "plain run failed"

# Job state and exit code of job $1 (an array task: JOB_K) as "STATE EXIT".
job_state() {
  scontrol -o show job "$1" 2>/dev/null |
    sed -n 's/.*JobState=\([A-Z_]*\).* ExitCode=\([0-9:]*\).*/\1 \2/p' | head -n 1
}

# Waits up to $2 s for job $1 to end; prints its "STATE EXIT".
wait_job() {
  local until=$((SECONDS + $2)) state
  while :; do
    state="$(job_state "$1")"
    case "$state" in
      COMPLETED* | FAILED* | CANCELLED* | TIMEOUT* | NODE_FAIL* | OUT_OF_MEMORY*)
        echo "$state"
        return 0
        ;;
    esac
    if [ $SECONDS -ge $until ]; then
      echo "still ${state:-unknown} after $2 s: $(squeue -h 2>&1 | tr '\n' ';')"
      return 1
    fi
    sleep 0.3
  done
}

# Runs slurm_batch.sh with JOINTKIN=$1 into folder $2 (name $3); sets $array, $merge.
submit() {
  local output
  output="$(JOINTKIN="$1" bash "$source/scripts/slurm_batch.sh" "$setup" 3 --out "$2/merged.h5" \
    --name "$3" --cpus 1 --time 5 --mem 500M 2>&1)" || fail "slurm_batch.sh: $output"
  echo "$output" | sed 's/^/    /'
  array="$(echo "$output" | sed -n 's/.*shards job \([0-9]*\).*/\1/p')"
  merge="$(echo "$output" | sed -n 's/.*merge job \([0-9]*\).*/\1/p')"
  [ -n "$array" ] && [ -n "$merge" ] || fail "no job ids in: $output"
  echo "$output" | grep -q "logs and shard files in $2/merged.slurm" || fail "the logs folder is not named"
}

# 1: the example batch in 3 shards.
dry="$(JOINTKIN="$cli" bash "$source/scripts/slurm_batch.sh" "$setup" 3 --out "$work/dry/merged.h5" \
  --dry-run -p test -t 10 -- --qos=normal)" || fail "--dry-run failed"
echo "$dry" | grep -q "^sbatch --parsable --job-name=jointkin-merged --array=1-3 .*--partition=test --time=10 --qos=normal" ||
  fail "--dry-run does not print the array's sbatch with the options passed through: $dry"
echo "$dry" | grep -q "^sbatch .*--dependency=afterany:" || fail "--dry-run prints no merge: $dry"
[ ! -e "$work/dry" ] || fail "--dry-run wrote $work/dry"
[ -z "$(squeue -h)" ] || fail "--dry-run submitted a job"

echo "slurm test: 1. three shards and the merge"
submit "$cli" "$work/run1" jk-run1
state="$(wait_job "$merge" 60)" || fail "merge job: $state"
[ "$state" = "COMPLETED 0:0" ] || fail "merge job ended $state: $(cat "$work/run1/merged.slurm/logs/merge.log")"
for k in 1 2 3; do
  [ "$(job_state "${array}_$k")" = "COMPLETED 0:0" ] || fail "shard $k: $(job_state "${array}_$k")"
  [ -s "$work/run1/merged.slurm/logs/shard-$k.log" ] || fail "no log of shard $k"
done
[ "$(scontrol -o show job "$merge" | sed -n 's/.* JobName=\([^ ]*\).*/\1/p')" = "jk-run1.merge" ] ||
  fail "the merge job is not named jk-run1.merge"
$python "$here/compare_results.py" "$work/run1/merged.h5" "$work/plain.h5" || fail "run 1 differs"

# 2: task 2 requeued while jointkin is midway. A stand-in JOINTKIN stops the
# first attempt of shard 2 (SIGSTOP) once its temporary file exists, so the
# requeue meets it running. Slurm's SIGCONT and SIGTERM then end it: exit 143
# with its finished subjects kept, or, the example's subjects being small, exit
# 0 when it finishes before the SIGTERM lands (seen on a 2-core machine). Where
# jointkin finishes before the stand-in sees its temporary file, the task is
# held running instead (the gate file says which). The second attempt, the
# real jointkin, takes whatever the first one finished (from its temporary
# file or its output) and must leave the same result.
echo "slurm test: 2. shard 2 requeued midway"
gate="$work/run2/stopped"
mkdir -p "$work/run2"
cat >"$work/run2/jointkin" <<EOF
#!/usr/bin/env bash
if [ "\${SLURM_ARRAY_TASK_ID:-}" = 2 ] && [ "\${SLURM_RESTART_COUNT:-0}" = 0 ]; then
  "$cli" "\$@" & pid=\$!
  # Builtins only, not to miss the moment on a busy machine.
  until compgen -G "$work/run2/merged.slurm/*.shard-2-of-3.h5.partial-*" >/dev/null; do
    kill -0 \$pid 2>/dev/null || break
  done
  if kill -STOP \$pid 2>/dev/null; then
    echo "== gate: jointkin stopped midway" > $gate
    wait \$pid
    exit \$?
  fi
  # It finished first: the task is held running instead, its output complete.
  echo "== gate: jointkin had finished, the task is held" > $gate
  sleep 300
fi
exec "$cli" "\$@"
EOF
chmod +x "$work/run2/jointkin"
submit "$work/run2/jointkin" "$work/run2" jk-run2
slurm_wait_for "[ -e $gate ]" 30 || fail "shard 2 never reached the gate: $(job_state "${array}_2")"
[ "$(job_state "${array}_2")" = "RUNNING 0:0" ] || fail "shard 2 is not running at the gate: $(job_state "${array}_2")"
scontrol requeue "${array}_2" || fail "scontrol requeue ${array}_2 failed"
# Slurm holds a requeued job back (its BeginTime, about two minutes ahead);
# the test does not wait for that.
slurm_wait_for "job_state ${array}_2 | grep -q ^PENDING" 20 || fail "requeued task: $(job_state "${array}_2")"
echo "    requeued ${array}_2 at $(date +%T): $(scontrol -o show job "${array}_2" | grep -o 'EligibleTime=[^ ]*')"
scontrol update JobId="${array}_2" StartTime=now || fail "cannot start the requeued task now"
state="$(wait_job "$merge" 90)" || fail "merge job after the requeue: $state"
[ "$state" = "COMPLETED 0:0" ] || fail "merge job ended $state: $(cat "$work/run2/merged.slurm/logs/merge.log")"
log2="$work/run2/merged.slurm/logs/shard-2.log"
grep -q "attempt 2" "$log2" || fail "shard 2 did not run a second time: $(cat "$log2")"
[ "$(grep -c "jointkin exit 0" "$log2")" -ge 1 ] && [ "$(tail -n 1 "$log2")" = "== shard 2 of 3: jointkin exit 0" ] ||
  fail "the second attempt of shard 2 did not succeed: $(cat "$log2")"
! compgen -G "$work/run2/merged.slurm/*.partial-*" >/dev/null ||
  fail "a temporary file is left: $(ls "$work/run2/merged.slurm/")"
echo "    $(cat "$gate"); shard 2 log: $(grep -E '^== |taken from|stopped by' "$log2" | tr '\n' ' ')"
$python "$here/compare_results.py" "$work/run2/merged.h5" "$work/plain.h5" || fail "run 2 differs"

# 3: shard 1 crashes without a file; the merge names its subjects.
echo "slurm test: 3. shard 1 crashes"
"$cli" run "$setup" --shard 1/3 --out "$work/shard-1-of-3.h5" --quiet || fail "plain shard 1 failed"
lost="$(h5ls "$work/shard-1-of-3.h5/subjects" | awk '{print $1}' | sort | paste -sd, -)"
[ "$(echo "$lost" | tr ',' '\n' | wc -l)" -eq 2 ] || fail "shard 1 of 3 should hold 2 of the 6 subjects: $lost"
mkdir -p "$work/run3"
cat >"$work/run3/jointkin" <<EOF
#!/usr/bin/env bash
[ "\${SLURM_ARRAY_TASK_ID:-}" = 1 ] && [ "\$1" = run ] && { echo "stand-in crash" >&2; exit 134; }
exec "$cli" "\$@"
EOF
chmod +x "$work/run3/jointkin"
submit "$work/run3/jointkin" "$work/run3" jk-run3
state="$(wait_job "$merge" 60)" || fail "merge job after a crashed shard: $state"
mergelog="$work/run3/merged.slurm/logs/merge.log"
[ "$state" = "FAILED 3:0" ] || fail "merge job ended $state, not exit 3: $(cat "$mergelog")"
[ "$(job_state "${array}_1")" = "FAILED 134:0" ] || fail "shard 1: $(job_state "${array}_1")"
grep -q "shard 1 of 3 wrote no" "$mergelog" || fail "the merge does not name shard 1: $(cat "$mergelog")"
for s in ${lost//,/ }; do
  grep -q "subject $s is missing" "$mergelog" || fail "the merge does not name $s: $(cat "$mergelog")"
done
$python "$here/compare_results.py" "$work/run3/merged.h5" "$work/plain.h5" --missing "$lost" ||
  fail "run 3 differs"

# The merged file then finishes with one run of the setup on it: it takes the
# subjects there and computes the missing ones.
"$cli" run "$setup" --out "$work/run3/merged.h5" --quiet || fail "the run completing run 3 failed"
$python "$here/compare_results.py" "$work/run3/merged.h5" "$work/plain.h5" || fail "run 3 completed differs"

echo "slurm test: OK in $((SECONDS - start)) s"
