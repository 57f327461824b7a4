#!/usr/bin/env bash
# Installs jointkin's build and test dependencies from Debian's packages.
# Idempotent: packages already present are left alone, so a second run costs
# a second. Needs root (or sudo).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libsimbody-dev libeigen3-dev libhdf5-dev libtinyxml2-dev libmatio-dev zlib1g-dev
  libssl-dev libcli11-dev libxxhash-dev
  libgtest-dev libbenchmark-dev
  clang libclang-rt-14-dev
  python3 python3-numpy python3-scipy python3-h5py python3-pandas python3-matplotlib
  python3-dev pybind11-dev python3-pybind11 python3-pytest
  hdf5-tools
  octave
  slurm-wlm munge  # ctest 'slurm': a one-node Slurm for scripts/slurm_batch.sh
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install_deps: run as root or install sudo" >&2; exit 1; }
  sudo="sudo"
fi
echo "install_deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
