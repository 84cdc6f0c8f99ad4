#!/usr/bin/env bash
# First README command: install, build, and run the main example: the hopper discharging
# through five hole sizes, fitted to the Beverloo law (2-4 minutes on 2 cores).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/bootstrap.sh"
cd "$ROOT/examples/hopper"
"$ROOT/.venv/bin/python" run_beverloo.py
echo "pkddem: example done; see examples/hopper/beverloo.png and beverloo.md"
