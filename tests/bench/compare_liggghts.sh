#!/usr/bin/env bash
# The in.soilbin work in tilth and in LIGGGHTS on this machine, in one call, and the ratio.
#
#   tests/bench/compare_liggghts.sh            # 3 seeds each, 25000 settle + 12500 cut steps, v 1 m/s, c 5 Ns/m
#   SEEDS="1" SETTLE=5000 CUT=2500 tests/bench/compare_liggghts.sh   # a quick look
#   THREADS=1 tests/bench/compare_liggghts.sh  # one thread against one rank (no waiting on a partner)
#
# The LIGGGHTS side is tests/bench/liggghts/ (in.soilbin and make_tool_stl.py, the tool it cuts
# with); runs are written to out/bench_liggghts/ (WORK=... to change).
#
# tilth runs the SHIPPED example solver/scenarios/soilbin_liggghts.json (the in.soilbin work: same
# balls, box, contact law, dt, skin, insertion region, settle/cut steps, blade pose and speed; passed
# explicitly with --scenario, override with SCENARIO=...), so the mean draft compared here is that
# example's. tilth runs with THREADS (default 2) OpenMP threads (`tilth bench soilbin --threads 2`), LIGGGHTS with
# as many ranks (`mpirun --allow-run-as-root -np 2`). The runs alternate (tilth seed 1, LIGGGHTS seed 1, tilth seed 2, ...)
# so both codes see the same machine load; they never run at the same time (that would put four
# threads on two cores). The machine is shared, so both codes sleep rather than spin while they wait
# for each other's threads or ranks (OMP_WAIT_POLICY=passive for tilth, OMPI_MCA_mpi_yield_when_idle=1
# for LIGGGHTS; set either to override): under another job's load a spinning waiter burns the core
# its partner needs (beside a 2-thread job, tilth's cut ran 20x slower spinning than sleeping). Throughput = 10,000 x cut steps / cut-phase wall time. The mean horizontal
# tool force is taken over the last 0.3 m of travel: every step in tilth, every 100th step (thermo) in
# LIGGGHTS. Acceptance (issue 2): tilth cut throughput >= 1.25 x LIGGGHTS's; mean force within 20%.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
TILTH="${TILTH:-$repo/build/apps/tilth}"
SETTLE="${SETTLE:-25000}"
CUT="${CUT:-12500}"
V="${V:-1.0}"
C="${C:-5}"
SEEDS="${SEEDS:-1 2 3}"
THREADS="${THREADS:-2}"  # tilth's OpenMP threads and LIGGGHTS's MPI ranks
WINDOW="${WINDOW:-0.3}"
SCENARIO="${SCENARIO:-$repo/solver/scenarios/soilbin_liggghts.json}"
# The LIGGGHTS input and the tool generator, shipped beside this script.
inputs="$here/liggghts"
work="${WORK:-$repo/out/bench_liggghts}"
mkdir -p "$work"

[ -x "$TILTH" ] || { echo "compare_liggghts: $TILTH not built (run ./scripts/build.sh or set TILTH=...)" >&2; exit 2; }
if ! command -v liggghts >/dev/null 2>&1 || ! command -v mpirun >/dev/null 2>&1; then
  echo "compare_liggghts: installing liggghts and openmpi-bin with apt-get" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends liggghts openmpi-bin
fi

[ -f "$inputs/in.soilbin" ] || { echo "compare_liggghts: $inputs/in.soilbin is missing" >&2; exit 2; }
if ! (cd "$work" && python3 "$inputs/make_tool_stl.py") 2>/dev/null; then
  "$TILTH" bench soilbin --scenario "$SCENARIO" --write-tool-stl "$work/tool.stl"
fi

# Seeds: LIGGGHTS needs primes > 10000. Seed 1 is the file as shipped.
pdd_seed() { case "$1" in 1) echo 32452843;; 2) echo 49979687;; 3) echo 86028121;; *) echo "compare_liggghts: seed $1 has no prime pair (use 1-3)" >&2; exit 2;; esac; }
ins_seed() { case "$1" in 1) echo 32452867;; 2) echo 67867967;; 3) echo 104395301;; esac; }

echo "machine: $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)" >&2
echo "tilth scenario: $SCENARIO (shipped example of in.soilbin); LIGGGHTS input: $inputs/in.soilbin" >&2
for s in $SEEDS; do
  echo "seed $s: tilth ..." >&2
  OMP_PROC_BIND=${OMP_PROC_BIND:-false} OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive} "$TILTH" bench soilbin --scenario "$SCENARIO" --threads "$THREADS" --seed "$s" --settle-steps "$SETTLE" \
    --cut-steps "$CUT" --v "$V" --c "$C" > "$work/tilth_$s.json"
  echo "seed $s: liggghts ..." >&2
  sed -e "s/32452843/$(pdd_seed "$s")/; s/32452867/$(ins_seed "$s")/; s/^thermo[[:space:]]\+1000[[:space:]]*$/thermo 100/" \
    "$inputs/in.soilbin" > "$work/in.soilbin.$s"
  (cd "$work" && OMPI_MCA_mpi_yield_when_idle=${OMPI_MCA_mpi_yield_when_idle:-1} mpirun --allow-run-as-root -np "$THREADS" liggghts -var settle "$SETTLE" -var cut "$CUT" -var c "$C" \
     -var v "$V" -in "in.soilbin.$s" -log "log_$s.lammps" > "screen_$s.txt" 2>&1) || {
    echo "compare_liggghts: liggghts failed (see $work/log_$s.lammps)" >&2; exit 1; }
done

SCENARIO="$SCENARIO" python3 - "$work" "$CUT" "$V" "$WINDOW" $SEEDS <<'PY'
import json, os, re, sys
work, cut, v, window = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
seeds = sys.argv[5:]
dt = 4e-5
def liggghts(seed):
    txt = open(f"{work}/log_{seed}.lammps").read()
    loops = [(float(m.group(1)), int(m.group(2))) for m in re.finditer(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", txt)]
    settle_t, settle_n = loops[-2]
    cut_t, cut_n = loops[-1]
    # thermo rows of the last run: step atoms ke v_fx cpu
    last = txt.rsplit("v_fx", 1)[1]
    rows = []
    for line in last.splitlines()[1:]:
        f = line.split()
        if len(f) >= 5 and f[0].isdigit():
            rows.append((int(f[0]), float(f[3])))
        elif line.startswith("Loop time"):
            break
    s0 = rows[0][0]
    total = (rows[-1][0] - s0) * v * dt
    win = [fx for st, fx in rows if (st - s0) * v * dt >= total - window - 1e-12 and st > s0]
    return {"settle_psps": 10000 * settle_n / settle_t, "settle_s": settle_t, "cut_psps": 10000 * cut_n / cut_t,
            "cut_s": cut_t, "fx": sum(win) / len(win), "samples": len(win)}
def tilth(seed):
    j = json.load(open(f"{work}/tilth_{seed}.json"))
    return {"settle_psps": j["settle"]["particle_steps_per_second"], "settle_s": j["settle"]["wall_s"],
            "cut_psps": j["cut"]["particle_steps_per_second"], "cut_s": j["cut"]["wall_s"], "fx": j["cut"]["mean_force_x_N"]}
T = [tilth(s) for s in seeds]
L = [liggghts(s) for s in seeds]
mean = lambda xs: sum(xs) / len(xs)
for s, t, l in zip(seeds, T, L):
    print(f"seed {s}: tilth    settle {t['settle_psps']/1e6:6.2f} M p-steps/s ({t['settle_s']:.1f} s)  cut {t['cut_psps']/1e6:6.2f} M p-steps/s ({t['cut_s']:.1f} s)  Fx {t['fx']:8.1f} N")
    print(f"seed {s}: LIGGGHTS settle {l['settle_psps']/1e6:6.2f} M p-steps/s ({l['settle_s']:.1f} s)  cut {l['cut_psps']/1e6:6.2f} M p-steps/s ({l['cut_s']:.1f} s)  Fx {l['fx']:8.1f} N ({l['samples']} samples)")
tc, lc = mean([t["cut_psps"] for t in T]), mean([l["cut_psps"] for l in L])
ts, ls = mean([t["settle_psps"] for t in T]), mean([l["settle_psps"] for l in L])
tf, lf = mean([t["fx"] for t in T]), mean([l["fx"] for l in L])
summary = {"tilth_scenario": os.environ["SCENARIO"], "seeds": seeds, "cut_steps": cut, "v_m_s": v, "window_m": window,
           "tilth": {"settle_psps": ts, "cut_psps": tc, "mean_fx_N": tf},
           "liggghts": {"settle_psps": ls, "cut_psps": lc, "mean_fx_N": lf},
           "cut_throughput_ratio": tc / lc, "settle_throughput_ratio": ts / ls, "force_ratio": tf / lf,
           "pass_throughput": tc / lc >= 1.25, "pass_force": abs(tf / lf - 1) <= 0.2}
print(json.dumps(summary, indent=2))
PY
