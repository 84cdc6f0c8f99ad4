#!/usr/bin/env bash
# First README command: install, build, and run the main example.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/bootstrap.sh"
cd "$ROOT/examples/settle"
"$ROOT/bin/lmp" -in in.settle -log log.settle
"$ROOT/.venv/bin/python" plot_settle.py
echo "pkddem: example done; see examples/settle/settle.png and log.settle"
