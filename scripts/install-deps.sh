#!/usr/bin/env bash
# Installs what granflow needs on Debian 12 (as root); installs nothing that is already there.
#   WITH_LAMMPS=1  also the lammps package, for bench/run-lammps-comparison.sh
#   WITH_FUZZER=1  also clang and libFuzzer, for the manifest fuzzer (.ci/run)
#   WITH_TIDY=1    also clang-tidy (clang-tidy-14, run-clang-tidy-14), for scripts/tidy.sh
set -euo pipefail
packages=(g++ cmake ninja-build pkg-config libeigen3-dev libboost-dev libboost-program-options-dev
          nlohmann-json3-dev libgsl-dev catch2 gnuplot-nox python3-scipy
          libmd4c-dev libmd4c-html0-dev
          pybind11-dev python3-dev python3-numpy python3-pandas python3-pytest)
# The manifest fuzzer in .ci/run: clang with libFuzzer.
if [ "${WITH_FUZZER:-0}" = 1 ]; then packages+=(clang libclang-rt-14-dev); fi
# scripts/tidy.sh: clang-tidy-14 and run-clang-tidy-14.
if [ "${WITH_TIDY:-0}" = 1 ]; then packages+=(clang-tidy); fi
if [ "${WITH_LAMMPS:-0}" = 1 ]; then packages+=(lammps); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then exit 0; fi
if [ "$(id -u)" != 0 ]; then
  echo "granflow: these Debian packages are missing: ${missing[*]}" >&2
  echo "run this script as root (or: sudo apt-get install ${missing[*]})" >&2
  exit 2
fi
echo "granflow: installing ${missing[*]}" >&2
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
