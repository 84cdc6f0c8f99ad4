#!/usr/bin/env bash
# Installs what pkddem needs and builds the plugin. Idempotent: each step is skipped when done.
#   Debian packages -> .venv (pinned LAMMPS + MPICH wheels, numpy, matplotlib) -> build/ (CMake;
#   with LIGGGHTS installed it also builds build/liggghts/pkddem-liggghts, on Debian's Open MPI)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

# liggghts, libliggghts-dev (LIGGGHTS 3.8) and libopenmpi-dev (its MPI): for pkddem-liggghts
DEBIAN_PACKAGES=(cmake g++ ninja-build libgtest-dev python3-venv liggghts libliggghts-dev libopenmpi-dev)
missing=()
for pkg in "${DEBIAN_PACKAGES[@]}"; do
  dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
if ((${#missing[@]})); then
  echo "pkddem: installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
fi

# The venv is rebuilt only when requirements.txt changes.
stamp=".venv/.requirements.sha256"
want="$(sha256sum requirements.txt | cut -d' ' -f1)"
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "pkddem: creating .venv from requirements.txt"
  python3 -m venv .venv
  .venv/bin/pip install -q --upgrade pip
  .venv/bin/pip install -q -r requirements.txt
  echo "$want" > "$stamp"
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE="$ROOT/.venv/bin/python" >/dev/null
cmake --build build
