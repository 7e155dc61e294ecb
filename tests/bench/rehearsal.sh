#!/usr/bin/env bash
# The rehearsal battery: data sets built the way the planted sets are, but with strengths, packings
# and covariates drawn afresh from a seed, run through the user's three commands
#   tilth fit JOB --out D && tilth diagnose D && tilth diagnose D --add best
# and scored against what was planted. It is a benchmark (hours of DEM runs), never tuned to: a new
# SEED draws new cases.
#
#   tests/bench/rehearsal.sh                          # every case, SEED from the clock (printed)
#   SEED=4711 tests/bench/rehearsal.sh                # the same draw again
#   SEED=4711 CASES="null_1 rolling_strong" tests/bench/rehearsal.sh   # some cases only
#   tests/bench/rehearsal.sh --list                   # the cases of this draw, nothing run
#   METHOD=emulator SEED=4711 tests/bench/rehearsal.sh   # fit on the emulator path, diagnose through designs
#
# Cases (each a reduced soil bin beside a reduced shear box, the undamped baseline with E_c free):
#   EFFECT_strong, EFFECT_weak for every registered effect (damping_line, rolling_resistance,
#   capillary, tool_friction): the effect planted at a clear strength and at one near what the data
#   resolve; porosity_off: a cause outside the registry (the soil looser than the held porosity,
#   stated as a held parameter with its plausible range); null_1..null_4: nothing planted.
# Per case: six speeds drawn in [0.9, 3.6] m/s, a depth in [0.20, 0.25] m, three normal stresses in
# [10, 40] kPa, 3% noise, each data value the mean of four specimens whose seeds (50000-89999) no
# committed set uses; the model averages two specimens of its own (seeds from the job's).
#
# Output: OUT (default out/rehearsal_SEED, out/rehearsal_emulator_SEED with METHOD=emulator)/CASE/{specs,data,fit,...}, one row per case in
# OUT/cases.tsv, the totals against the holds of issue 28 in OUT/summary.md. A finished case is
# never run again (rerun the same SEED to resume an interrupted battery).
# Needs: a built tilth (TILTH=..., default build/apps/tilth) and jq (installed with apt-get if missing).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
TILTH="${TILTH:-$repo/build/apps/tilth}"
SEED="${SEED:-$(date +%s)}"
THREADS="${THREADS:-2}"
suffix=""; [ "${METHOD:-lm}" = emulator ] && suffix="emulator_"
OUT="${OUT:-$repo/out/rehearsal_$suffix$SEED}"
CASES="${CASES:-}"
# lm: the baseline by Levenberg–Marquardt, two specimens per prediction, the score-test diagnosis.
# emulator: the emulator path, one specimen per run (the design averages over packings), the
# diagnosis through designs (docs/diagnosis.md, section 8).
METHOD="${METHOD:-lm}"
case "$METHOD" in lm|emulator) ;; *) echo "rehearsal: METHOD must be lm or emulator, not '$METHOD'" >&2; exit 2;; esac
list_only=0
[ "${1:-}" = "--list" ] && list_only=1

[ -x "$TILTH" ] || { echo "rehearsal: $TILTH not built (run ./scripts/build.sh or set TILTH=...)" >&2; exit 2; }
if ! command -v jq >/dev/null 2>&1; then
  echo "rehearsal: installing jq with apt-get" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq jq >/dev/null
fi

ALL_CASES="damping_line_strong damping_line_weak rolling_resistance_strong rolling_resistance_weak
capillary_strong capillary_weak tool_friction_strong tool_friction_weak porosity_off null_1 null_2 null_3 null_4"
[ -n "$CASES" ] || CASES="$ALL_CASES"

# uniform LO HI TAG: a number in [LO, HI) from the SHA-256 of SEED and TAG (its first 32 bits over
# 2^32), so a case's draw does not depend on which other cases run.
uniform() {
  local h
  h=$(printf '%s' "$SEED:$3" | sha256sum | cut -c1-8)
  awk -v h="$((16#$h))" -v lo="$1" -v hi="$2" 'BEGIN { printf "%.6g", lo + (hi - lo) * h / 4294967296 }'
}
integer() { awk -v x="$(uniform "$1" "$(($2 + 1))" "$3")" 'BEGIN { printf "%d", int(x) }'; }

# planted CASE: the JSON object of the data's parameters beyond the baseline's, and the effect
# `--add best` should keep ("none" for a null).
planted() {
  local c="$1"
  case "$c" in
    damping_line_strong | damping_line_weak)
      local c0 zero
      if [ "$c" = damping_line_strong ]; then c0=$(uniform 40 70 "$c:c0"); else c0=$(uniform 15 25 "$c:c0"); fi
      zero=$(uniform 2.5 4.5 "$c:zero")   # the speed where c(v) reaches zero
      echo "{\"damping_c0\": $c0, \"damping_c1\": $(awk -v a="$c0" -v z="$zero" 'BEGIN{printf "%.6g", -a/z}')} damping_line" ;;
    rolling_resistance_strong) echo "{\"rolling_mu_r\": $(uniform 0.08 0.15 "$c")} rolling_resistance" ;;
    rolling_resistance_weak) echo "{\"rolling_mu_r\": $(uniform 0.03 0.05 "$c")} rolling_resistance" ;;
    capillary_strong) echo "{\"capillary_water\": $(uniform 0.05 0.10 "$c")} capillary" ;;
    capillary_weak) echo "{\"capillary_water\": $(uniform 0.02 0.035 "$c")} capillary" ;;
    # Strong: well inside the effect's range [0.2, 2.5], so a refit need not end on its bound.
    tool_friction_strong) echo "{\"tool_mu_ratio\": $(uniform 0.25 0.4 "$c")} tool_friction" ;;
    tool_friction_weak) echo "{\"tool_mu_ratio\": $(uniform 0.5 0.65 "$c")} tool_friction" ;;
    porosity_off) echo "{\"porosity\": $(uniform 0.39 0.41 "$c")} held:porosity" ;;
    null_*) echo "{} none" ;;
    *) echo "rehearsal: unknown case '$c' (expected one of: $(echo $ALL_CASES))" >&2; exit 2 ;;
  esac
}

# The paper's final values (section 3.9) without damping: the baseline and the data share them.
BASE='{"E_c": 550000, "kappa": 2, "mu": 0.6, "pb_sigma": 20000, "pb_tau": 10000, "pb_kn": 5000000, "pb_ks": 2500000}'

write_case() {
  local c="$1" dir="$2" extra="$3"
  mkdir -p "$dir/specs" "$dir/data"
  local depth speeds stresses seeds
  depth=$(uniform 0.20 0.25 "$c:depth")
  speeds=$(for k in 1 2 3 4 5 6; do uniform 0.9 3.6 "$c:speed$k"; echo; done | sort -g | paste -sd, -)
  stresses=$(for k in 1 2 3; do integer 10000 40000 "$c:stress$k"; echo; done | sort -g | paste -sd, -)
  seeds=$(for k in 1 2 3 4; do integer 50000 89999 "$c:seed$k"; echo; done | paste -sd, -)
  local params
  params=$(jq -n --argjson b "$BASE" --argjson e "$extra" '$b + $e')
  jq -n --argjson p "$params" --arg c "$c" --argjson depth "$depth" --argjson speeds "[$speeds]" \
    --argjson seeds "[$seeds]" --argjson noise_seed "$(integer 1 999999 "$c:noise_bin")" '{
      format: "tilth.synthesis_spec/1", name: ("rehearsal_" + $c + "_soil_bin"),
      description: ("Rehearsal battery case " + $c + " (tests/bench/rehearsal.sh, SEED in the directory name): reduced soil bin, draft and vertical force, mean of four specimens. Synthetic: NOT a measurement."),
      kind: "soil_bin", simulator: "dem.soil_bin",
      scenario: {fidelity: "reduced", depth_m: $depth}, parameters: $p,
      points: [$speeds[] | {covariates: {speed_m_s: .}, observables: ["draft_N", "vertical_N"]}],
      noise: {relative: 0.03}, seed: $noise_seed, model_seeds: $seeds, min_replicates: 3}' >"$dir/specs/soil_bin.json"
  jq -n --argjson p "$params" --arg c "$c" --argjson stresses "[$stresses]" --argjson seeds "[$seeds]" \
    --argjson noise_seed "$(integer 1 999999 "$c:noise_box")" '{
      format: "tilth.synthesis_spec/1", name: ("rehearsal_" + $c + "_shear_box"),
      description: ("Rehearsal battery case " + $c + ": reduced shear box beside the soil bin, same parameters and specimens. Synthetic: NOT a measurement."),
      kind: "shear_box", simulator: "dem.shear_box", scenario: {fidelity: "reduced"}, parameters: $p,
      points: [$stresses[] | {covariates: {normal_stress_Pa: .}, observables: ["peak_shear_Pa", "residual_shear_Pa", "shear_stiffness_Pa_m"]}],
      noise: {relative: 0.03}, seed: $noise_seed, model_seeds: $seeds, min_replicates: 3}' >"$dir/specs/shear_box.json"
  local reps=2 optimiser='{"method": "lm", "max_evaluations": 10, "diff_step": 0.05}'
  [ "$METHOD" = emulator ] && { reps=1; optimiser='{"method": "emulator"}'; }
  jq -n --arg c "$c" --argjson seed "$(integer 1 9999 "$c:job_seed")" --argjson reps "$reps" \
    --argjson optimiser "$optimiser" '{
      name: ("undamped baseline, rehearsal case " + $c),
      datasets: [{file: "data/soil_bin.json", id: "soil_bin", simulator: "dem.soil_bin", replicates: $reps},
                 {file: "data/shear_box.json", id: "shear_box", simulator: "dem.shear_box", replicates: $reps}],
      parameters: {E_c: {bounds: [200000, 4000000], scale: "log", start: 550000}, kappa: 2, mu: 0.6,
                   pb_kn: 5000000, pb_ks: 2500000, pb_sigma: 20000, pb_tau: 10000,
                   porosity: {value: 0.3736, fixed: true, bounds: [0.33, 0.42]}},
      optimiser: $optimiser, seed: $seed}' >"$dir/job.json"
}

# score CASE DIR PLANTED_JSON EXPECTED: one TSV row from the case's fit, diagnosis and refit.
score() {
  local c="$1" dir="$2" extra="$3" expected="$4"
  local p_base first first_sig kept rms_before rms_after worse inside ratio
  p_base=$(jq -r '.chi2_p_value // .p_value // "nan"' "$dir/fit/fit.json")
  first=$(jq -r '[.candidates[] | select(.rank == 1)][0].effect // "none"' "$dir/fit/diagnosis.json")
  first_sig=$(jq -r '[.candidates[] | select(.rank == 1)][0].significant // false' "$dir/fit/diagnosis.json")
  [ "$first_sig" = true ] || first="none"
  if [ -f "$dir/fit/before_after.json" ] && [ "$first" != none ]; then
    local ba="$dir/fit/before_after.json"
    kept=$(jq -r .effect "$ba")
    rms_before=$(jq -r .error_before.rms_whitened_residual "$ba")
    rms_after=$(jq -r .error_after.rms_whitened_residual "$ba")
    worse=$(jq -r .refit_worse_than_baseline "$ba")
    ratio=$(jq -r '.drop.ratio_secant // .drop.ratio' "$ba")
    # Every planted parameter the refit frees: inside its 95% interval?
    inside=$(jq -r --argjson e "$extra" '[.effect_parameters[] | select($e[.name] != null) |
               ($e[.name] >= (.interval[0] | tonumber) and $e[.name] <= (.interval[1] | tonumber))] |
               if length == 0 then "-" elif all then "yes" else "no" end' "$ba")
  else
    kept="none"; rms_before=$(jq -r '(.chi2 / .n_points) | sqrt' "$dir/fit/fit.json"); rms_after="-"
    worse="-"; ratio="-"; inside="-"
  fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$c" "$expected" "$p_base" "$first" "$kept" "$rms_before" \
    "$rms_after" "$worse" "$inside" "$ratio" "$extra"
}

run_case() {
  local c="$1" dir="$OUT/$1"
  local pl extra expected
  pl=$(planted "$c"); extra="${pl% *}"; expected="${pl##* }"
  if [ "$list_only" = 1 ]; then echo "$c: planted $extra, expected $expected"; return; fi
  [ -f "$dir/row.tsv" ] && { cat "$dir/row.tsv"; return; }
  write_case "$c" "$dir" "$extra"
  local q=(--threads "$THREADS" --quiet)
  (cd "$dir" &&
    "$TILTH" synthesize specs/soil_bin.json --out data/soil_bin.json "${q[@]}" &&
    "$TILTH" synthesize specs/shear_box.json --out data/shear_box.json "${q[@]}" &&
    "$TILTH" fit job.json --out fit "${q[@]}" >fit.log 2>&1 &&
    "$TILTH" diagnose fit "${q[@]}" >diagnose.log 2>&1) || { echo "rehearsal: case $c failed (see $dir/*.log)" >&2; return 0; }
  (cd "$dir" && "$TILTH" diagnose fit --add best "${q[@]}" >add.log 2>&1) || true  # exit 2: nothing significant
  score "$c" "$dir" "$extra" "$expected" | tee "$dir/row.tsv"
}

mkdir -p "$OUT"
echo "rehearsal battery SEED=$SEED into $OUT" >&2
header=$'case\tplanted\tbaseline_chi2_p\tranked_first\tkept_by_add_best\trms_before\trms_after\trefit_worse\tplanted_inside\tdrop_ratio\tplanted_values'
[ "$list_only" = 1 ] || echo "$header" >"$OUT/cases.tsv"
for c in $CASES; do run_case "$c" | { [ "$list_only" = 1 ] && cat || tee -a "$OUT/cases.tsv"; }; done
[ "$list_only" = 1 ] && exit 0

# Totals against the holds (issue 28): kept ≥ 90% of planted cases, no refit worse than its
# baseline, RMS after ≤ 1.5, planted inside ≥ 90%, nulls clean ≥ 95%, drop ratio in [0.5, 2] ≥ 80%.
awk -F'\t' -v seed="$SEED" 'NR > 1 {
    if ($2 == "none") { nulls++; if ($4 == "none") clean++; next }
    planted++; if ($5 == $2) kept++
    if ($8 == "true") worse++
    if ($7 != "-") { refits++; if ($7 + 0 <= 1.5) low++ }
    if ($9 == "yes") inside++
    if ($10 != "-" && $10 + 0 >= 0.5 && $10 + 0 <= 2) ratio_ok++
  }
  function pct(a, b) { return b > 0 ? sprintf("%d/%d (%.0f%%)", a, b, 100 * a / b) : "-" }
  END {
    print "# Rehearsal battery, SEED " seed "\n"
    print "| measure | result | hold |"; print "|---|---|---|"
    print "| planted effect kept by --add best | " pct(kept, planted) " | >= 90% |"
    print "| refits worse than their baseline | " worse + 0 " | 0 |"
    print "| refits with RMS after <= 1.5 | " pct(low, refits) " | all |"
    print "| planted values inside their intervals | " pct(inside, planted) " | >= 90% |"
    print "| nulls with nothing significant | " pct(clean, nulls) " | >= 95% |"
    print "| actual drop within x2 of the predicted | " pct(ratio_ok, planted) " | >= 80% |"
  }' "$OUT/cases.tsv" | tee "$OUT/summary.md"
