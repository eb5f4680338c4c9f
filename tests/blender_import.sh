#!/usr/bin/env bash
# CTest: generate walks for a procedural rig and (where the data is) a CMU rig, import each in
# Blender headless (tests/blender_import.py), and check the rig's bone count, the frame range
# and a travelling root. Usage: blender_import.sh ANYRIG BLENDER DATA_DIR
set -euo pipefail
anyrig=$1 blender=$2 data=${ANYRIG_DATA:-$3}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
field() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, {'d': d}))" "$@"; }

check() {  # RIG MODEL MIN_TRAVEL_IN_HEIGHTS
  local rig=$1 model=$2 share=$3 out="$work/out_$(basename "$1")"
  "$anyrig" generate --model "$model" --rig "$rig" -o "$out" --backend cpu >/dev/null
  "$anyrig" info "$rig" --json "$work/info.json" >/dev/null 2>&1
  local bones frames travel
  bones=$(field "$work/info.json" "d['joint_count']")
  frames=$(field "$model" "d['config']['frames']")
  travel=$(field "$work/info.json" "$share * d['rest_height']")
  "$blender" -b --factory-startup --python-exit-code 1 --python "$here/blender_import.py" -- \
    "$out" "$bones" "$frames" "$travel" >"$work/blender.log" 2>&1 || { cat "$work/blender.log"; exit 1; }
  grep -E "bones, frames|BLENDER IMPORT OK" "$work/blender.log"
}

"$anyrig" synth --out "$work/train" --rigs 12 --seed 4 >/dev/null 2>&1
"$anyrig" synth --out "$work/rig" --rigs 1 --seed 4242 >/dev/null 2>&1
"$anyrig" train --data "$work/train" -o "$work/model.json" --frames 60 --backend cpu >/dev/null 2>&1
check "$(ls "$work"/rig/*.bvh)" "$work/model.json" 0.3   # a 2 s walk covers well over 0.3 heights
if [ -d "$data/cmu-walk" ]; then
  "$anyrig" train --data "$data/cmu-walk" -o "$work/cmu.json" --backend cpu >/dev/null 2>&1
  check "$data/cmu-walk/07_01.bvh" "$work/cmu.json" 0.3
else
  echo "real data not found at $data/cmu-walk: the CMU rig is not checked"
fi
