#!/usr/bin/env bash
# The main job on the embedded default: install and build, write the procedural walk set, train
# on it, generate three gait cycles for a rig the model has not seen (BVH and glTF), and report
# where they went, how they compare with the generator's own walk for that rig, and where the
# preview page that plays both is.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
anyrig=build/anyrig
out=out/main-job
rm -rf "$out"
"$anyrig" synth --out "$out/train" --rigs 40 --seed 1
"$anyrig" synth --out "$out/new-rig" --rigs 1 --seed 777     # a rig (and walk) not in the training set
"$anyrig" train --data "$out/train" -o "$out/model.json" --json "$out/train.json"
rig=$(ls "$out"/new-rig/*.bvh | head -n 1)
"$anyrig" info "$rig" | head -n 7
"$anyrig" generate --model "$out/model.json" --rig "$rig" -o "$out/walk.bvh" --cycles 3 --json "$out/generate.json"
"$anyrig" generate --model "$out/model.json" --rig "$rig" -o "$out/walk.glb" --cycles 3 >/dev/null   # the same walk as glTF
"$anyrig" preview "$out/walk.glb" --compare "$rig" -o "$out/walk.html" >/dev/null 2>&1   # beside the generator's own walk
echo "main job done: the walk is $out/walk.bvh (and $out/walk.glb, glTF in metres)"
echo "  see it in a web browser: $out/walk.html (the generated walk, orange, beside the rig's own, blue)"
echo "  in Blender 3.4: README 'Opening the walks in Blender'"
