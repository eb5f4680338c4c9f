#!/usr/bin/env bash
# CTest: generate walks for a procedural rig and (where the data is) a CMU rig, import each in
# Blender headless (tests/blender_import.py), and check the rig's bone count, the frame range
# and a travelling root (or the joint generate says carries the travel). Usage: blender_import.sh ANYRIG BLENDER DATA_DIR
set -euo pipefail
anyrig=$1 blender=$2 data=${ANYRIG_DATA:-$3}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
field() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, {'d': d}))" "$@"; }

check() {  # RIG MODEL MIN_TRAVEL_IN_HEIGHTS MAX_TRAVEL_IN_HEIGHTS [generate flags]
  local rig=$1 model=$2 share=$3 most=$4 out="$work/out_$(basename "$1")"
  shift 4
  "$anyrig" generate --model "$model" --rig "$rig" -o "$out" --json "$work/gen.json" --backend cpu "$@" >/dev/null
  "$anyrig" info "$rig" --json "$work/info.json" >/dev/null 2>&1
  local bones frames travel max_travel mover
  bones=$(field "$work/info.json" "d['joint_count']")
  mover=$(field "$work/gen.json" "d.get('travel_joint', '')")  # a rig with a root helper names it
  frames=$(field "$work/gen.json" "d['frames']")
  travel=$(field "$work/info.json" "$share * d['rest_height']")
  max_travel=$(field "$work/info.json" "$most * d['rest_height']")
  "$blender" -b --factory-startup --python-exit-code 1 --python "$here/blender_import.py" -- \
    "$out" "$bones" "$frames" "$travel" "$max_travel" "$mover" >"$work/blender.log" 2>&1 || { cat "$work/blender.log"; exit 1; }
  echo "generate $* for $(basename "$rig"):"
  grep -E "bones, frames|BLENDER IMPORT OK" "$work/blender.log"
}

"$anyrig" synth --out "$work/train" --rigs 12 --seed 4 >/dev/null 2>&1
"$anyrig" synth --out "$work/rig" --rigs 1 --seed 4242 >/dev/null 2>&1
"$anyrig" train --data "$work/train" -o "$work/model.json" --backend cpu >/dev/null 2>&1
rig=$(ls "$work"/rig/*.bvh)
check "$rig" "$work/model.json" 0.3 1e9 --cycles 3     # three steps of a walk cover well over 0.3 heights
check "$rig" "$work/model.json" 0 0.05 --cycles 2 --in-place   # the hub stays over the origin
"$anyrig" train --data "$work/train" -o "$work/paper.json" --frames 60 --paper --backend cpu >/dev/null 2>&1
check "$rig" "$work/paper.json" 0.3 1e9                # the paper's method: T = 60 frames, 2 s
if [ -d "$data/cmu-walk" ]; then
  "$anyrig" train --data "$data/cmu-walk" -o "$work/cmu.json" --backend cpu >/dev/null 2>&1
  check "$data/cmu-walk/07_01.bvh" "$work/cmu.json" 0.3 1e9 --cycles 3
  for rig in "$data"/other-rigs/bandai-namco/dataset-2_walk_normal_001.bvh \
             "$data"/other-rigs/lafan1-karstm/walk2_subject1_walk2.bvh \
             "$data"/other-rigs/reallusion-cc-dragonforged/002_01.bvh; do
    [ -f "$rig" ] && check "$rig" "$work/cmu.json" 0.3 1e9 --cycles 3
  done
else
  echo "real data not found at $data/cmu-walk: the CMU and other-rig checks are not run"
fi
