#!/usr/bin/env bash
# What a second MPI worker rank buys a DEM fit, and what MPI costs per simulation.
#
#   tests/bench/mpi_speedup.sh                 # the reduced shear-box twin fit, max_evaluations 8
#   EVALS=4 WORK=/tmp/speedup tests/bench/mpi_speedup.sh
#
# The job is tests/bench/dem_twin_shear_box (reduced-fidelity dem.shear_box, three normal stresses,
# LM) with its budget cut to EVALS evaluations; its data are synthesized once. It is fitted three
# times, each into a fresh output directory (fresh run store) and a fresh specimen cache, so every
# run does the same work:
#   plain    `tilth fit --threads 1`, no MPI: one simulation at a time, the single-simulation time;
#   1 worker `mpirun -np 2 tilth fit` (rank 0 is the master, it does not simulate);
#   2 workers `mpirun -np 3 tilth fit`.
# MPI workers run 1 thread per simulation. Printed: each run's wall time and simulations, the
# speed-up of 2 workers over 1, and the per-simulation overhead of MPI (1 worker's wall time per
# simulation minus the plain run's). The three runs never overlap (on 2 cores they would share them).
# Each run makes its one specimen afresh (its own cache), so specimen generation is in every wall
# time alike; with 2 workers both may make it at once in the first batch.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
TILTH="${TILTH:-$repo/build/apps/tilth}"
EVALS="${EVALS:-8}"
work="${WORK:-$(mktemp -d /tmp/tilth_mpi_speedup.XXXXXX)}"
[ -x "$TILTH" ] || { echo "mpi_speedup: $TILTH not built (run ./scripts/build.sh or set TILTH=...)" >&2; exit 2; }
command -v mpirun >/dev/null 2>&1 || {
  echo "mpi_speedup: mpirun not found; install Open MPI as ./scripts/setup.sh does (apt-get install openmpi-bin libopenmpi-dev)" >&2
  exit 2
}
mkdir -p "$work"
cp "$here/dem_twin_shear_box/spec.json" "$here/dem_twin_shear_box/job.json" "$work/"
cd "$work"
python3 - "$EVALS" <<'PY'
import json, sys
j = json.load(open("job.json"))
j["optimiser"]["max_evaluations"] = int(sys.argv[1])
json.dump(j, open("job.json", "w"), indent=2)
PY
export CI=true OMPI_MCA_btl_vader_single_copy_mechanism=none
TILTH_SPECIMEN_CACHE="$work/cache-data" "$TILTH" synthesize spec.json --out data.json --quiet --threads 1

mpi=(mpirun --allow-run-as-root --oversubscribe --bind-to none)
# run NAME [LAUNCHER...]: one fit into the fresh directory NAME; prints "NAME wall_s simulations".
run() {
  local name="$1"
  shift
  rm -rf "$work/$name" "$work/cache-$name"
  TILTH_SPECIMEN_CACHE="$work/cache-$name" "$@" "$TILTH" fit job.json --out "$name" --threads 1 --quiet --no-report \
    > "$work/$name.log" 2>&1 || { echo "mpi_speedup: the $name fit failed; see $work/$name.log" >&2; exit 1; }
  python3 -c "import json; f = json.load(open('$name/fit.json')); print('$name', f['wall_s'], f['simulations'])"
}
{
  run plain
  run worker1 "${mpi[@]}" -np 2
  run worker2 "${mpi[@]}" -np 3
} > "$work/times.txt"
python3 - "$work/times.txt" "$EVALS" <<'PY'
import sys
t = {n: (float(w), int(s)) for n, w, s in (l.split() for l in open(sys.argv[1]))}
(wp, sp), (w1, s1), (w2, s2) = t["plain"], t["worker1"], t["worker2"]
print(f"reduced shear-box twin fit, max_evaluations {sys.argv[2]}, 1 thread per simulation")
for label, w, n in (("plain (no MPI)", wp, sp), ("mpirun -np 2 (1 worker)", w1, s1), ("mpirun -np 3 (2 workers)", w2, s2)):
    print(f"{label:<25} {w:7.1f} s for {n} simulations, {w / n:.3f} s per simulation")
print(f"speed-up 1 -> 2 workers: {w1 / w2:.2f}x")
print(f"MPI overhead per simulation (1 worker against plain): {w1 / s1 - wp / sp:+.3f} s "
      f"({100 * ((w1 / s1) / (wp / sp) - 1):+.1f}%)")
PY
echo "runs and logs: $work"
