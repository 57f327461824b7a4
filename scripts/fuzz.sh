#!/usr/bin/env bash
# Fuzzes the file parsers with libFuzzer + AddressSanitizer + UBSan.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET ...]
#
# SECONDS_PER_TARGET defaults to 60. TARGETs are c3d trc csv mat model_xml
# setup_xml (default: all), i.e. tests/fuzz/fuzz_<target>.cpp: C3D (readC3dFile and
# readC3dTrial), TRC (readTrcTrial), CSV (readCsvTrial), MAT (readMatTrial,
# matio and HDF5), the model XML (readModelText) and the setup XML
# (readSetupFile, with the bundled models and examples beside it).
#
# What it does:
#   1. Configures a clang build in build-fuzz/ (-DJOINTKIN_BUILD_FUZZERS=ON);
#      the whole library is compiled with
#      -fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined
#      through CMAKE_CXX_FLAGS, asserts on (build type "Fuzz": -O1 -g).
#   2. Builds the targets and fuzz_make_seeds, which writes the seed corpora
#      and dictionaries from tests/data/c3d, examples/ and models/ into
#      build-fuzz/tests/fuzz/corpora (no seed is committed).
#   3. Runs the targets two at a time (one per core) for SECONDS each with
#      -max_total_time (-timeout=10 s per input, -rss_limit_mb=2048). Each
#      keeps its corpus in build-fuzz/fuzz-runs/<target>/corpus, which grows
#      across invocations (FUZZ_FRESH=1 starts empty). An out-of-memory or
#      timeout input is saved and the target restarts for the time left (up
#      to FUZZ_MAX_RESTARTS=20 times); a crash, leak or sanitizer report ends
#      that target's run.
#      The committed regression corpus tests/fuzz/corpus/<target>/ is read
#      too. With FUZZ_SAVE_CORPUS=1, after the run the inputs of the grown
#      corpus that reach code the committed one does not are merged into it
#      (libFuzzer -merge=1; inputs over FUZZ_SAVE_MAX_BYTES, 32768 by
#      default, are left out to keep the repository small): commit them.
#   4. Prints per target: executions per second, total executions, corpus
#      files (now and at the start), coverage (libFuzzer "cov"), fuzzer
#      starts, and the out-of-memory, timeout and crash inputs found.
#      Reproducers and the logs with the stacks go to /tmp/fuzz-crashes/
#      <target>/ (FUZZ_CRASH_DIR). Rerun one with
#      build-fuzz/tests/fuzz/fuzz_<target> /tmp/fuzz-crashes/<target>/crash-...
#   Exit status: 0 when nothing was found, 1 when any target crashed, leaked,
#   ran out of memory or timed out, 2 on a usage error.
#
# Tests: the fuzz build also registers ctest tests with label "fuzz":
# fuzz_seed_corpora and fuzz_<target>_smoke (2000 inputs each from the
# seeds with a fixed seed, JOINTKIN_FUZZ_SMOKE_RUNS; about 1 minute in all).
# They exist only in a build with
# JOINTKIN_BUILD_FUZZERS=ON, never in the ordinary build; after this script
# (or with FUZZ_SMOKE_ONLY=1, which builds and runs only them):
#   ctest --test-dir build-fuzz -L fuzz
# How CI runs them is the lead's decision.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FUZZ_BUILD_DIR:-$root/build-fuzz}
crash_dir=${FUZZ_CRASH_DIR:-/tmp/fuzz-crashes}
all_targets=(c3d trc csv mat model_xml setup_xml)

seconds=60
if [[ $# -gt 0 ]]; then
  if [[ ! $1 =~ ^[0-9]+$ ]]; then
    echo "usage: scripts/fuzz.sh [SECONDS_PER_TARGET] [${all_targets[*]}]" >&2
    exit 2
  fi
  seconds=$1
  shift
fi
targets=("$@")
[[ ${#targets[@]} -eq 0 ]] && targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  if [[ ! " ${all_targets[*]} " =~ " $t " ]]; then
    echo "fuzz.sh: unknown target '$t' (known: ${all_targets[*]})" >&2
    exit 2
  fi
done

sanitizers="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined"
cmake -S "$root" -B "$build" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_CXX_FLAGS="-O1 -g -fno-omit-frame-pointer $sanitizers" \
  -DCMAKE_C_FLAGS="-O1 -g -fno-omit-frame-pointer $sanitizers" \
  -DJOINTKIN_BUILD_TESTS=ON -DJOINTKIN_BUILD_BENCHMARKS=OFF -DJOINTKIN_BUILD_FUZZERS=ON >/dev/null
make -C "$build" -j2 --no-print-directory fuzz_make_seeds "${targets[@]/#/fuzz_}" >/dev/null

if [[ ${FUZZ_SMOKE_ONLY:-0} == 1 ]]; then
  regex=$(IFS='|'; echo "fuzz_seed_corpora|fuzz_(${targets[*]})_smoke")
  exec ctest --test-dir "$build" -L fuzz -R "$regex" --output-on-failure
fi

fuzz_bin=$build/tests/fuzz
corpora=$fuzz_bin/corpora
"$fuzz_bin/fuzz_make_seeds" "$root" "$corpora"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# Runs one target for $seconds in total. An out-of-memory or timeout input
# is saved and the fuzzer restarts on its corpus for the time left (at most
# $max_restarts times), so one slow or greedy input does not end the run;
# a crash, leak or sanitizer report ends it. Writes $dir/summary.
max_restarts=${FUZZ_MAX_RESTARTS:-20}
run_target() {
  local t=$1 dir=$build/fuzz-runs/$1
  [[ ${FUZZ_FRESH:-0} == 1 ]] && rm -rf "$dir"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  rm -f "$dir/artifacts/"* "$dir/"log.*
  local before start left segment=0 status=0 execs=0 n cov="?" stop=""
  local committed=()
  [[ -d $root/tests/fuzz/corpus/$t ]] && committed=("$root/tests/fuzz/corpus/$t")
  before=$(find "$dir/corpus" -type f | wc -l)
  start=$(date +%s)
  while :; do
    left=$((start + seconds - $(date +%s)))
    [[ $left -le 0 ]] && break
    segment=$((segment + 1))
    set +e
    "$fuzz_bin/fuzz_$t" -max_total_time="$left" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -dict="$corpora/$t.dict" -artifact_prefix="$dir/artifacts/" \
      "$dir/corpus" "$corpora/seeds/$t" "${committed[@]}" >"$dir/log.$segment" 2>&1
    status=$?
    set -e
    n=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log.$segment" | tail -1)
    execs=$((execs + ${n:-0}))
    c=$(grep -oE 'cov: [0-9]+' "$dir/log.$segment" | tail -1 | cut -d' ' -f2 || true)
    [[ -n $c ]] && cov=$c
    [[ $status == 0 ]] && break
    if grep -qE 'ERROR: libFuzzer: (out-of-memory|timeout)' "$dir/log.$segment" &&
      [[ $segment -le $max_restarts ]]; then
      continue
    fi
    stop="exit $status"
    break
  done
  local elapsed=$(($(date +%s) - start))
  [[ $elapsed -lt 1 ]] && elapsed=1
  local ooms timeouts crashes
  ooms=$(find "$dir/artifacts" -name 'oom-*' | wc -l)
  timeouts=$(find "$dir/artifacts" -name 'timeout-*' | wc -l)
  crashes=$(find "$dir/artifacts" -type f ! -name 'oom-*' ! -name 'timeout-*' ! -name 'slow-unit-*' | wc -l)
  [[ -n $stop && $crashes == 0 ]] && crashes="$stop"
  if [[ ${FUZZ_SAVE_CORPUS:-0} == 1 && -z $stop ]]; then
    local keep=$dir/keep
    rm -rf "$keep"
    mkdir -p "$keep" "$root/tests/fuzz/corpus/$t"
    find "$dir/corpus" -type f -size -"${FUZZ_SAVE_MAX_BYTES:-32768}"c -exec cp {} "$keep/" \;
    "$fuzz_bin/fuzz_$t" -merge=1 -timeout=10 -rss_limit_mb=2048 \
      "$root/tests/fuzz/corpus/$t" "$keep" >"$dir/log.merge" 2>&1 || echo "merge of $t failed: $dir/log.merge" >&2
  fi
  echo "$((execs / elapsed)) $execs $(find "$dir/corpus" -type f | wc -l) $before $cov $segment $ooms $timeouts $crashes" \
    >"$dir/summary"
}

# Two at a time, one per core.
running=0
for t in "${targets[@]}"; do
  if [[ $running -ge 2 ]]; then
    wait -n || true
    running=$((running - 1))
  fi
  echo "fuzzing $t for ${seconds} s ..."
  run_target "$t" &
  running=$((running + 1))
done
wait

failed=()
printf '\n%-10s %8s %12s %7s %7s %6s %5s %5s %8s %s\n' target "exec/s" executions corpus "(start)" \
  cov runs oom timeout crash
for t in "${targets[@]}"; do
  dir=$build/fuzz-runs/$t
  read -r rate execs corpus before cov segments ooms timeouts crashes <"$dir/summary"
  printf '%-10s %8s %12s %7s %7s %6s %5s %5s %8s %s\n' "$t" "$rate" "$execs" "$corpus" "$before" \
    "$cov" "$segments" "$ooms" "$timeouts" "$crashes"
  if [[ $ooms != 0 || $timeouts != 0 || $crashes != 0 ]]; then
    failed+=("$t")
    rm -rf "${crash_dir:?}/$t"
    mkdir -p "$crash_dir/$t"
    find "$dir/artifacts" -type f ! -name 'slow-unit-*' -exec cp {} "$crash_dir/$t/" \;
    for log in "$dir"/log.*; do
      grep -q 'ERROR\|runtime error\|invariant broken' "$log" && cp "$log" "$crash_dir/$t/"
    done
  fi
done

if [[ ${#failed[@]} -gt 0 ]]; then
  echo
  for t in "${failed[@]}"; do
    echo "== $t: reproducers and logs in $crash_dir/$t/"
    cat "$crash_dir/$t"/log.* |
      grep -E '^(==[0-9]+== ?ERROR|SUMMARY|.*runtime error|jointkin fuzz invariant)' | sort | uniq -c |
      head -8 || true
  done
  exit 1
fi
