#!/usr/bin/env bash
# Installs what is needed, builds, and runs every test (GoogleTest and the
# Python checks) through CTest. Exit status 0 only if all pass.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${JOINTKIN_BUILD_DIR:-$root/build}"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
cd "$build"
ctest --output-on-failure -j "$(nproc)"
