#!/usr/bin/env bash
# CTest: glTF walks as real clients see them. A test character is made by Blender's own tools
# (tests/gltf_blender_character.py: a procedural BVH rig imported, a box per bone skinned to it,
# exported as GLB); anyrig walks it (-o walk.glb, with a preview page) and a BVH rig (a
# skeleton-only GLB, in place). Each GLB written is imported by Blender headless
# (tests/gltf_blender_import.py: bones, the walk's frame range, the mesh deforms, the root
# travels) and loaded by three.js's GLTFLoader in Node (tests/gltf_three_check.js: no NaN); the
# preview page is rendered by headless Chromium, which must draw the figure (pixels differ from
# the page's empty scene) and log no error (the page's title).
# Usage: gltf_clients.sh ANYRIG BLENDER NODE CHROMIUM THREE_DIR
set -euo pipefail
anyrig=$1 blender=$2 node=$3 chromium=$4 three=$5
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python=/usr/bin/python3
field() { $python -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2], {}, {'d': d}))" "$@"; }
run_blender() {  # SCRIPT ARGS...: fails with Blender's log
  local script=$1
  shift
  "$blender" -b --factory-startup --python-exit-code 1 --python "$here/$script" -- "$@" >"$work/blender.log" 2>&1 ||
    { cat "$work/blender.log"; echo "FAILED: blender $script $*"; exit 1; }
  grep -E "bones|vertices|OK" "$work/blender.log"
}
browser() {
  timeout 120 "$chromium" --headless --no-sandbox --disable-gpu --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --user-data-dir="$(mktemp -d -p "$work")" \
    --window-size=800,600 --virtual-time-budget=1500 "$@" 2>>"$work/chromium.log"
}

"$anyrig" synth --out "$work/train" --rigs 12 --seed 4 >/dev/null 2>&1
"$anyrig" synth --out "$work/rig" --rigs 1 --seed 4242 >/dev/null 2>&1
"$anyrig" train --data "$work/train" -o "$work/model.json" --backend cpu >/dev/null 2>&1
rig=$(ls "$work"/rig/*.bvh)
run_blender gltf_blender_character.py "$rig" "$work/character.glb" --no-animation

# The character walks: the whole asset back with the walk, three cycles and the closing key.
"$anyrig" generate --model "$work/model.json" --rig "$work/character.glb" -o "$work/walk.glb" --cycles 3 \
  --preview "$work/walk.html" --json "$work/gen.json" --backend cpu >/dev/null
"$anyrig" info "$work/character.glb" --json "$work/info.json" >/dev/null 2>&1
bones=$(field "$work/info.json" "d['joint_count']")
keys=$(field "$work/gen.json" "d['frames']")
run_blender gltf_blender_import.py "$work/walk.glb" "$bones" "$keys" 30 1.0 100 1
"$node" "$here/gltf_three_check.js" "$three" "$work/walk.glb" "$keys" "$bones"

# The same at 60 fps: twice the keys over the same time.
"$anyrig" generate --model "$work/model.json" --rig "$work/character.glb" -o "$work/walk60.glb" --cycles 3 --fps 60 \
  --json "$work/gen60.json" --backend cpu >/dev/null
keys60=$(field "$work/gen60.json" "d['frames']")
[ "$keys60" -ge $((2 * keys - 3)) ] || { echo "FAILED: --fps 60 wrote $keys60 keys against $keys at 30"; exit 1; }
run_blender gltf_blender_import.py "$work/walk60.glb" "$bones" "$keys60" 60 1.0 100 1

# A BVH rig in place: a skeleton-only GLB, in metres, whose root stays put.
"$anyrig" generate --model "$work/model.json" --rig "$rig" -o "$work/skeleton.glb" --cycles 2 --in-place \
  --json "$work/gen_sk.json" --backend cpu >/dev/null
sk_keys=$(field "$work/gen_sk.json" "d['frames']")
sk_bones=$(field "$work/gen_sk.json" "d['joints']")
run_blender gltf_blender_import.py "$work/skeleton.glb" "$sk_bones" "$sk_keys" 30 0 0.05 0
"$node" "$here/gltf_three_check.js" "$three" "$work/skeleton.glb" "$sk_keys" "$sk_bones"

# The title of preview page PAGE once it holds PATTERN (grep's): a loaded machine can end the
# browser's virtual time before the page has loaded its walk and drawn it, so the page is read
# up to three times; the last title read either way.
title_with() {
  local t=""
  for _ in 1 2 3; do
    t=$(browser --dump-dom "file://$work/$1" | grep -o "<title>[^<]*</title>" || true)
    echo "$t" | grep -q "$2" && break
  done
  echo "$t"
}

# The preview page in a browser: the figure drawn, no error; and a page comparing two walks.
# A loaded machine can end the browser's virtual time before the page has loaded its walk and
# drawn it, so each page is looked at up to three times: a page that never draws fails.
drawn=0
for _ in 1 2 3; do
  browser --screenshot="$work/walk.png" "file://$work/walk.html"
  browser --screenshot="$work/empty.png" "file://$work/walk.html#empty"
  if $python "$here/gltf_png_diff.py" "$work/walk.png" "$work/empty.png" 0.005 30 40; then drawn=1; break; fi
done
[ "$drawn" = 1 ] || { echo "FAILED: the preview draws no figure"; exit 1; }
# The viewpoints: #view=feet starts from the side, just above the ground (the title names the
# view), a picture of other pixels than the front view's; a view the page does not have is an
# error on the page.
viewed=0
for _ in 1 2 3; do
  browser --screenshot="$work/feet.png" "file://$work/walk.html#view=feet"
  if $python "$here/gltf_png_diff.py" "$work/walk.png" "$work/feet.png" 0.02 30 40; then viewed=1; break; fi
done
[ "$viewed" = 1 ] || { echo "FAILED: the feet view draws the front view's picture"; exit 1; }
for check in "walk.html#view=feet&t=0.4:anyrig preview: ok: .*, view feet" "walk.html#view=top:anyrig preview: error: no view \"top\"" \
             "walk.html#t=soon:anyrig preview: error: no time \"soon\""; do
  page=${check%%:*} want=${check#*:}
  title=$(title_with "$page" "anyrig preview: \(ok\|error\)")
  echo "$page: $title"
  echo "$title" | grep -q "$want" || { echo "FAILED: $page did not report $want"; exit 1; }
done
"$anyrig" preview "$work/walk.glb" --compare "$rig" -o "$work/compare.html" >/dev/null 2>&1
for check in "walk.html:1 figure(s), $bones bones, 1 skinned mesh" "compare.html:2 figure(s)"; do
  page=${check%%:*} want=${check#*:}
  title=$(title_with "$page" "anyrig preview: \(ok\|error\)")
  echo "$page: $title"
  case "$title" in
    *"anyrig preview: ok: $want"*) ;;
    *) echo "FAILED: $page did not report ok: $want"; cat "$work/chromium.log"; exit 1 ;;
  esac
done
# A rig with position channels on every joint (as Blender's exporter writes it) is drawn at its
# own size: three.js's BVH loader adds the OFFSET to position channels, which the page undoes.
$python "$here/bvh_position_channels.py" "$rig" "$work/rig6.bvh"
high() {  # RIG NAME: the figure's height in the title of a preview page of RIG's walk
  "$anyrig" generate --model "$work/model.json" --rig "$1" -o "$work/$2.bvh" --preview "$work/$2.html" --backend cpu \
    >"$work/$2.log" 2>&1 || { cat "$work/$2.log"; echo "FAILED: generate for $1"; exit 1; }
  title_with "$2.html" "[0-9.]* high" | grep -o "[0-9.]* high" | cut -d' ' -f1 || true
}
h3=$(high "$rig" high3)
h6=$(high "$work/rig6.bvh" high6)
echo "preview height: 3-channel rig $h3, 6-channel rig $h6"
$python -c "import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); sys.exit(0 if a > 0 and abs(b - a) <= 0.02 * a else 1)" "$h3" "$h6" ||
  { echo "FAILED: the preview draws the 6-channel rig at another size"; exit 1; }
# A rig whose root joint is named "root" (a game engine's ground bone), in centimetres: three.js
# binds a track of a node named root to the animation's own root object, outside the glTF
# scene's scale to metres, and the page's figure walked a hundred times too far. The page walks
# it from glTF as far as from BVH.
"$anyrig" info "$rig" --json "$work/rig_info.json" >/dev/null 2>&1
to_cm=$(field "$work/rig_info.json" "170 / d['rest_height']")  # a 170 cm body
$python "$here/bvh_root_cm.py" "$rig" "$work/rig_cm.bvh" "$to_cm"
"$anyrig" info "$work/rig_cm.bvh" | grep -q "units guess *centimetres" || { echo "FAILED: the rewritten rig is not in centimetres"; exit 1; }
"$anyrig" generate --model "$work/model.json" --rig "$work/rig_cm.bvh" -o "$work/cm.glb" --cycles 3 --backend cpu >/dev/null 2>&1
"$anyrig" generate --model "$work/model.json" --rig "$work/rig_cm.bvh" -o "$work/cm.bvh" --cycles 3 --backend cpu >/dev/null 2>&1
walks() {  # WALK PAGE: how far the page's figure walks, metres, from its title
  "$anyrig" preview "$work/$1" -o "$work/$2" >/dev/null 2>&1
  title_with "$2" "walks [0-9.]* m" | grep -o "walks [0-9.]* m" | cut -d' ' -f2 || true
}
d_glb=$(walks cm.glb cm_glb.html)
d_bvh=$(walks cm.bvh cm_bvh.html)
echo "preview travel, root named root, centimetres: glTF $d_glb m, BVH $d_bvh m"
$python -c "import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); sys.exit(0 if b > 0.5 and abs(a - b) <= 0.05 * b else 1)" "$d_glb" "$d_bvh" ||
  { echo "FAILED: the preview walks the glTF rig another distance than the BVH rig"; exit 1; }
if [ -n "${ANYRIG_PREVIEW_PNG:-}" ]; then cp "$work/walk.png" "$ANYRIG_PREVIEW_PNG"; fi
echo "GLTF CLIENTS OK"
