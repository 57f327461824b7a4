#!/usr/bin/env bash
# Configures and builds jointkin (Release) into build/ (or $JOINTKIN_BUILD_DIR).
# With CI set, warnings are errors.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${JOINTKIN_BUILD_DIR:-$root/build}"
werror=OFF
[ -n "${CI:-}" ] && werror=ON
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DJOINTKIN_WERROR="$werror" >/dev/null
cmake --build "$build" -j "$(nproc)"
