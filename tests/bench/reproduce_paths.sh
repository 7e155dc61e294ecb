#!/usr/bin/env bash
# The reduced reproduction (the demo's job) on both calibration paths in one call, scored
# against issue 28's holds for the emulator path.
#
#   tests/bench/reproduce_paths.sh                  # OUT=out/reproduce_paths, 2 threads
#   OUT=/tmp/paths RESUME=1 tests/bench/reproduce_paths.sh   # continue an interrupted run
#
# Runs `tilth reproduce --fidelity reduced --path both` (plans experiments_data/reference/
# reproduce_reduced.json and reproduce_reduced_emulator.json, each with its own store under OUT),
# prints OUT/paths.md, then checks the emulator path's report:
#   every planted value inside its interval; E_c and pb_tau within 5%; damping_c0 and damping_c1
#   half-widths at most 1.3x their data-only (Cramer-Rao) bound; the draft after the refit within
#   4% or 2 noise units at every speed; fewer simulations than 1,212; under 600 s.
# Exit 0 when every hold is met, 1 when one is not (each is printed), 2 on a failed run.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
TILTH="${TILTH:-$repo/build/apps/tilth}"
OUT="${OUT:-$repo/out/reproduce_paths}"
THREADS="${THREADS:-2}"
[ -x "$TILTH" ] || { echo "reproduce_paths: $TILTH not built (run ./scripts/build.sh or set TILTH=...)" >&2; exit 2; }
command -v jq >/dev/null 2>&1 || { echo "reproduce_paths: jq not found (apt-get install jq)" >&2; exit 2; }
resume=()
[ -n "${RESUME:-}" ] && resume=(--resume)
cd "$repo"
"$TILTH" reproduce --fidelity reduced --path both --out "$OUT" --threads "$THREADS" "${resume[@]}" --quiet || exit 2
cat "$OUT/paths.md"

report="$OUT/emulator/report.json"
fails=0
hold() {  # hold NAME JQ-BOOLEAN-EXPRESSION DETAIL-EXPRESSION
  local ok detail
  ok=$(jq -r "$2" "$report")
  detail=$(jq -r "$3" "$report")
  if [ "$ok" = "true" ]; then echo "hold  ok   $1: $detail"; else echo "hold  MISS $1: $detail"; fails=$((fails + 1)); fi
}
final='[.parameters[] | select(.stage != "held" and .stage != "tied")] | group_by(.name) | map(last)'
echo
echo "Emulator path against issue 28's holds ($report):"
hold "planted inside" "$final | all(.planted_in_interval != false)" \
  "$final | map(\"\(.name) \(.planted_in_interval)\") | join(\", \")"
hold "E_c and pb_tau within 5%" \
  '[.parameters[] | select(.stage == "static" and (.name == "E_c" or .name == "pb_tau"))] | all((.relative_to_planted | fabs) <= 0.05)' \
  '[.parameters[] | select(.stage == "static" and (.name == "E_c" or .name == "pb_tau")) | "\(.name) \(.relative_to_planted * 100 | . * 10 | round / 10)%"] | join(", ")'
hold "c0, c1 half-width <= 1.3x data-only" \
  "$final | map(select(.name == \"damping_c0\" or .name == \"damping_c1\")) | (length == 2) and all(.half_width_vs_data_only != null and .half_width_vs_data_only <= 1.3)" \
  "$final | map(select(.name == \"damping_c0\" or .name == \"damping_c1\") | \"\(.name) \(.half_width_vs_data_only)\") | join(\", \")"
hold "draft within 4% or 2 noise units" \
  '.draft | all(.error_after != null and (((.error_after | fabs) <= 0.04) or ((.after_in_noise_units | fabs) <= 2)))' \
  '.draft | map("\(.x): \(.error_after * 1000 | round / 10)% (\(.after_in_noise_units * 100 | round / 100))") | join(", ")'
hold "fewer than 1212 simulations" '.timing.simulations < 1212' '.timing.simulations'
hold "under 600 s" '.timing.wall_s < 600' '.timing.wall_s | round'
echo "$fails hold(s) missed"
[ "$fails" -eq 0 ]
