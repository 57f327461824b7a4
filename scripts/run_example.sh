#!/usr/bin/env bash
# The main job on the bundled example: installs what is needed, builds, then
# runs jointkin on the document's static trial and the synthetic vertical jump.
# Output: build/example/jump.h5 and a summary on the terminal.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${JOINTKIN_BUILD_DIR:-$root/build}"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
mkdir -p "$build/example"
"$build/plugin/jointkin" run \
  --model "$root/models/knee_right.xml" \
  --static "$root/examples/static_trial.mat" \
  --trial "$root/examples/jump_dynamic.mat" \
  --subject subject01 \
  --out "$build/example/jump.h5"
