#!/usr/bin/env bash
# Regenerates the synthetic reference data sets of experiments_data/reference/ by running the
# committed `tilth synthesize` commands below (specs in experiments_data/reference/specs/).
#
#   scripts/regenerate_reference.sh [--tilth BIN] [--into DIR] [SET...]
#     SET: standin | reduced | paper | planted | planted:EFFECT   (default: standin reduced planted)
#          planted: the planted-effect DEM data of issue 6, in experiments_data/planted/
#          planted:EFFECT: one of them only (EFFECT: rolling, capillary, rolling_strong,
#          tool_friction, tool_friction_replicated, capillary_weak, null, damping,
#          rolling_strong_shear_box, null_shear_box, capillary_shear_box: their shear boxes alone),
#          e.g. planted:capillary
#     --tilth BIN  the tilth binary (default build/apps/tilth)
#     --into DIR   write into DIR/experiments_data/reference/ (specs copied there) instead of the
#                  source tree; the commands, run from DIR, are byte-for-byte the committed ones,
#                  so the files must come out identical (tests/apps/test_reproduce_reference.cpp)
# In the source tree the plans' checksums (reproduce_*.json) are refreshed afterwards.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
tilth="$root/build/apps/tilth"
into=""
sets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --tilth) tilth="$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"; shift 2 ;;
    --into) into="$2"; shift 2 ;;
    standin|reduced|paper|planted) sets+=("$1"); shift ;;
    planted:rolling|planted:capillary|planted:rolling_strong|planted:tool_friction|planted:tool_friction_replicated|planted:rolling_strong_shear_box|planted:null_shear_box|planted:capillary_shear_box|planted:capillary_weak|planted:null|planted:damping)
      sets+=("$1"); shift ;;
    *) echo "regenerate_reference.sh: unknown argument '$1' (expected --tilth BIN, --into DIR, standin, reduced, paper, planted, planted:EFFECT)" >&2; exit 2 ;;
  esac
done
[ ${#sets[@]} -gt 0 ] || sets=(standin reduced planted)
[ -x "$tilth" ] || { echo "regenerate_reference.sh: tilth binary '$tilth' not found (build first, or --tilth BIN)" >&2; exit 2; }

if [ -n "$into" ]; then
  for folder in reference planted; do
    mkdir -p "$into/experiments_data/$folder/specs"
    cp "$root"/experiments_data/$folder/specs/*.json "$into/experiments_data/$folder/specs/"
  done
  cd "$into"
else
  cd "$root"
fi

synth() {  # the committed command of one data set: synth NAME [FOLDER]
  local folder="${2:-reference}"
  "$tilth" synthesize "experiments_data/$folder/specs/$1.json" --out "experiments_data/$folder/$1.json" --quiet
}

planted() {  # one planted-effect set: its soil bin and, where it has one, its shear box
  case "$1" in
    damping) synth planted_damping_soil_bin planted ;;  # its job takes the tool-friction set's shear box (no tool there)
    tool_friction_replicated) synth planted_tool_friction_replicated_shear_box planted ;;  # four specimens; the soil bin is tool_friction's
    # A set's shear box alone (the slow tests PlantedRollingDem, PlantedNullDem, PlantedCapillaryDem fit only it).
    rolling_strong_shear_box|null_shear_box|capillary_shear_box) synth "planted_$1" planted ;;
    *)
      synth "planted_$1_soil_bin" planted
      synth "planted_$1_shear_box" planted
      ;;
  esac
}

for set in "${sets[@]}"; do
  case "$set" in
    standin)
      synth standin_shear_box
      synth standin_triaxial
      synth standin_soil_bin
      ;;
    reduced)
      synth shear_box_reduced
      synth triaxial_reduced
      synth soil_bin_reduced
      ;;
    planted)
      for effect in rolling capillary rolling_strong tool_friction tool_friction_replicated capillary_weak null damping; do planted "$effect"; done
      ;;
    planted:*) planted "${set#planted:}" ;;
    paper)
      synth shear_box_paper
      synth triaxial_paper
      synth soil_bin_paper
      ;;
  esac
  if [ -z "$into" ]; then
    plan="experiments_data/reference/reproduce_$set.json"
    # (An if, not `[ -f ] &&`: a set without a plan, such as planted, must not end the script with status 1.)
    if [ -f "$plan" ]; then "$tilth" reproduce --plan "$plan" --refresh-checksums; fi
  fi
done
