#!/usr/bin/env bash
# Installs what is needed, builds, and runs every test (GoogleTest and the
# Python checks) through CTest, then a short fuzz run of every parser (a
# clang/AddressSanitizer build in build-fuzz/, 2000 inputs per target).
# Exit status 0 only if all pass. JOINTKIN_SKIP_FUZZ=1 leaves the fuzz run out.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${JOINTKIN_BUILD_DIR:-$root/build}"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
(cd "$build" && ctest --output-on-failure -j "$(nproc)")
if [ -z "${JOINTKIN_SKIP_FUZZ:-}" ]; then
  FUZZ_SMOKE_ONLY=1 "$root/scripts/fuzz.sh" 60
fi
