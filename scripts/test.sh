#!/usr/bin/env bash
# Second README command: install and build as needed, then run the whole test suite.
#   PKDDEM_TEST_JOBS sets ctest's parallelism (default: number of cores).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/bootstrap.sh"
ctest --test-dir "$ROOT/build" --output-on-failure -j "${PKDDEM_TEST_JOBS:-$(nproc)}" "$@"
