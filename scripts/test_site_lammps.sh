#!/usr/bin/env bash
# Opt-in (not in .ci/run: it builds LAMMPS, 4-10 minutes on 2 cores): builds pkddem against
# a LAMMPS of the site's own, LAMMPS from Debian 12's source package (lammps 20220106, whose
# version.h says 29 Sep 2021, Update 2) on Debian's Open MPI, and runs the core integration
# tests with that lmp and Open MPI's mpirun on 1 and 2 ranks. Idempotent: each step is skipped
# when done. See docs/install.md, "The site's own LAMMPS (built from source)".
#   scripts/test_site_lammps.sh [lammps|plugin|test|all]
#     (default all; each phase needs the ones before; each prints its wall time)
#   PKDDEM_SITE (default: site/ beside the checkout): where the LAMMPS source (lammps/) and
#     build (lammps-build/) go, outside the repository; the plugin goes to build-site/
#   PKDDEM_SITE_JOBS (default 2): ninja's parallelism for the LAMMPS build
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SITE="${PKDDEM_SITE:-$(dirname "$ROOT")/site}"
PHASE="${1:-all}"
BUILD="$ROOT/build-site"
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"

stamp() { printf '%s %s\n' "$(date -u +%H:%M:%S)" "$*"; }
# Seconds since the phase began, for the wall times the script reports.
phase_start() { PHASE_T0=$(date +%s); stamp "begin: $1"; }
phase_end() { stamp "end: $1 ($(( $(date +%s) - PHASE_T0 )) s)"; }

install_debian_packages() {
  local missing=() pkg
  for pkg in "$@"; do dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg"); done
  ((${#missing[@]})) || return 0
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
}

# --- 1. LAMMPS from Debian's source package, built with CMake on Open MPI ---------------------
build_lammps() {
  phase_start "LAMMPS (Debian source) -> $SITE/lammps-build"
  install_debian_packages dpkg-dev cmake g++ ninja-build libopenmpi-dev openmpi-bin
  if ! compgen -G "$SITE/lammps/lammps-*/src/version.h" >/dev/null; then
    # deb-src for bookworm main, as a separate deb822 file beside Debian's own
    local list=/etc/apt/sources.list.d/debian-src.sources
    if ! grep -qs "deb-src" /etc/apt/sources.list.d/*.sources /etc/apt/sources.list; then
      printf '%s\n' "Types: deb-src" "URIs: http://deb.debian.org/debian" "Suites: bookworm" \
        "Components: main" "Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg" |
        $SUDO tee "$list" >/dev/null
    fi
    $SUDO apt-get update -qq
    mkdir -p "$SITE/lammps"
    (cd "$SITE/lammps" && apt-get source -qq lammps)
  fi
  local src; src="$(ls -d "$SITE"/lammps/lammps-*/ | head -n1)"
  src="${src%/}"
  # The packages the integration decks use: GRANULAR (fix wall/gran, fix pour, the stock
  # granular computes), RIGID (test_collision's fix rigid dumbbell), PLUGIN (plugin load).
  # Open MPI's wrapper, not any mpicxx that happens to be first on PATH.
  if [ ! -f "$SITE/lammps-build/build.ninja" ]; then
    cmake -S "$src/cmake" -B "$SITE/lammps-build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DBUILD_MPI=on -DMPI_CXX_COMPILER=/usr/bin/mpicxx -DMPI_C_COMPILER=/usr/bin/mpicc \
      -DBUILD_SHARED_LIBS=on -DPKG_GRANULAR=on -DPKG_RIGID=on -DPKG_PLUGIN=on \
      -DWITH_JPEG=off -DWITH_PNG=off -DWITH_FFMPEG=off >"$SITE/lammps-configure.log"
  fi
  nice -n 10 cmake --build "$SITE/lammps-build" -j "${PKDDEM_SITE_JOBS:-2}"
  phase_end "LAMMPS"
}

# --- 2. the plugin against that LAMMPS ---------------------------------------------------------
build_plugin() {
  phase_start "plugin -> $BUILD"
  local src; src="$(ls -d "$SITE"/lammps/lammps-*/src | head -n1)"
  cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DLAMMPS_SOURCE_DIR="$src" -DLAMMPS_BUILD_DIR="$SITE/lammps-build" \
    -DMPI_CXX_COMPILER=/usr/bin/mpicxx -DBUILD_TESTING=OFF >/dev/null
  nice -n 10 cmake --build "$BUILD" --target pkddemplugin
  phase_end "plugin"
}

# --- 3. the core integration tests, the same files as with the wheel ---------------------------
# Left out, as they need what this LAMMPS or build lacks: test_examples (the README deck and the
# examples use create_atoms ... overlap, newer dump_modify options, fix pour without fix
# gravity), test_guards (fix pour without fix gravity), test_stock_agreement (pair granular's
# newer damping models), test_hopper, test_sampler, test_rubblepile (the examples' studies),
# test_visualize (runs the examples), test_python_module (the wheel's Python module),
# test_liggghts_* (LIGGGHTS), test_hsdem_rebound (REBOUND, from the venv), test_docs (its
# unsupported-option cases need fix_modify's newer message naming the keyword; 29 Sep 2021
# says "Illegal fix_modify command").
CORE_TESTS=(test_single test_collision test_conservation test_friction test_wall_physics
            test_gravity test_hsdem_collisions test_hsdem_merges test_hsdem_gas test_hsdem_walls
            test_hsdem_overlap test_hsdem_bad_input test_parallel_restart test_wall_parallel_input
            test_bad_input test_citations)
run_tests() {
  phase_start "integration tests with $SITE/lammps-build/lmp"
  local py="$ROOT/.venv/bin/python"
  if [ ! -x "$py" ]; then
    install_debian_packages python3 python3-numpy
    py=python3
  fi
  export PKDDEM_ROOT="$ROOT" PKDDEM_BUILD="$BUILD" PKDDEM_WORK="$BUILD/work"
  export PKDDEM_LMP="$SITE/lammps-build/lmp" PKDDEM_MPIRUN=/usr/bin/mpirun
  # LAMMPS 29 Sep 2021 does not load plugins from LAMMPS_PLUGIN_PATH at start-up: each deck
  # begins with "plugin load" instead. Open MPI refuses root without the flag.
  export PKDDEM_PLUGIN_LOAD=1
  [ "$(id -u)" -eq 0 ] && export PKDDEM_MPIRUN_ARGS="--allow-run-as-root --oversubscribe"
  local t failed=()
  for t in "${CORE_TESTS[@]}"; do
    local t0; t0=$(date +%s)
    if "$py" "$ROOT/tests/integration/$t.py" >"$BUILD/$t.log" 2>&1; then
      stamp "PASS $t ($(( $(date +%s) - t0 )) s): $(tail -n1 "$BUILD/$t.log")"
    else
      stamp "FAIL $t ($(( $(date +%s) - t0 )) s): see $BUILD/$t.log"
      grep -E "^(FAIL|SKIP)" "$BUILD/$t.log" || true
      failed+=("$t")
    fi
  done
  phase_end "tests"
  echo "$(( ${#CORE_TESTS[@]} - ${#failed[@]} )) passed, ${#failed[@]} failed"
  ((${#failed[@]} == 0))
}

T0=$(date +%s)
case "$PHASE" in
  lammps) build_lammps ;;
  plugin) build_plugin ;;
  test) run_tests ;;
  all) build_lammps; build_plugin; run_tests; stamp "all phases: $(( $(date +%s) - T0 )) s" ;;
  *) echo "usage: $0 [lammps|plugin|test|all]" >&2; exit 2 ;;
esac
