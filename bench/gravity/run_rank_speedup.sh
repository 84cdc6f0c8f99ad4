#!/usr/bin/env bash
# fix gravity/tree on 1 and 2 MPI ranks: the "Modify" time per step (the tree) from LAMMPS's
# timing table, and the speed-up. Usage: bench/gravity/run_rank_speedup.sh [N]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
N="${1:-100000}"
work="$ROOT/bench/results"
for np in 1 2; do
  "$ROOT/.venv/bin/mpirun" -np "$np" "$ROOT/bin/lmp" -in "$ROOT/bench/gravity/in.ranks" -var N "$N" \
      -log "$work/gravity_ranks_np$np.log" -screen none
  awk -v np="$np" -v n="$N" '/^Loop time/ {steps=$9} /^Modify/ {t=$5}
       END {printf "np %d: %.4f s per step (Modify, max over ranks), %.2f us per atom-step\n",
            np, t/steps, 1e6*t/steps/n}' "$work/gravity_ranks_np$np.log"
done
