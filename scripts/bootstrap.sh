#!/usr/bin/env bash
# Installs what pkddem needs and builds the plugin. Idempotent: each step is skipped when done.
#   Debian packages -> .venv (pinned LAMMPS + MPICH wheels, numpy, matplotlib; pkddem's start-up
#   hook) -> build/ (CMake; with LIGGGHTS installed it also builds build/liggghts/pkddem-liggghts,
#   on Debian's Open MPI)
#   scripts/bootstrap.sh [apt] [venv] [build]   (default: all three, in that order)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PHASES=("$@")
((${#PHASES[@]})) || PHASES=(apt venv build)
for phase in "${PHASES[@]}"; do
  case "$phase" in apt|venv|build) ;; *) echo "bootstrap.sh: unknown phase '$phase' (apt, venv, build)" >&2; exit 2 ;; esac
done
wanted() { [[ " ${PHASES[*]} " == *" $1 "* ]]; }

# Debian packages not yet installed, of those named; returns 1 if apt-get failed.
install_debian_packages() {
  local missing=() pkg
  for pkg in "$@"; do
    dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
  done
  ((${#missing[@]})) || return 0
  echo "pkddem: installing Debian packages: ${missing[*]}"
  local SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq || return 1
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" || return 1
}

phase_apt() {
  install_debian_packages cmake g++ ninja-build libgtest-dev python3-venv
  # LIGGGHTS 3.8 and its Open MPI, for pkddem-liggghts: without them the LAMMPS plugin still
  # builds, and ctest shows tests/integration/test_liggghts_*.py as skipped (failed where CI=true or
  # PKDDEM_REQUIRE_LIGGGHTS=1: there LIGGGHTS is promised)
  install_debian_packages liggghts libliggghts-dev libopenmpi-dev ||
    echo "pkddem: WARNING: could not install liggghts, libliggghts-dev, libopenmpi-dev:" \
         "pkddem-liggghts is not built" >&2
}

phase_venv() {
  # The venv is rebuilt only when requirements.txt changes.
  local stamp want site_packages
  stamp=".venv/.requirements.sha256"
  want="$(sha256sum requirements.txt | cut -d' ' -f1)"
  if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "pkddem: creating .venv from requirements.txt"
    python3 -m venv .venv
    .venv/bin/pip install -q --upgrade pip
    .venv/bin/pip install -r requirements.txt
    echo "$want" > "$stamp"
  fi
  # The venv's start-up hook (python/pkddem_site.py, run through a .pth file): `import lammps`
  # then finds the wheel's libmpi and loads the plugin without bin/pkddem-env
  site_packages="$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_path("purelib"))')"
  cmp -s python/pkddem_site.py "$site_packages/pkddem_site.py" ||
    cp python/pkddem_site.py "$site_packages/pkddem_site.py"
  echo "import pkddem_site; pkddem_site.install()" > "$site_packages/pkddem_site.pth"
}

phase_build() {
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE="$ROOT/.venv/bin/python" >/dev/null
  cmake --build build
}

for phase in apt venv build; do
  if wanted "$phase"; then "phase_$phase"; fi
done
