// node tests/gltf_three_check.js THREE_DIR FILE.glb KEYS BONES
// Loads a written glTF walk with three.js's own GLTFLoader (Debian's libjs-three, the page's
// loader) and checks that the walk is there with KEYS keys on every track, that BONES bones
// come out, and that no number is NaN: not in the tracks, not in any bone's world matrix or
// any skinned mesh's bone matrices over the whole walk. Prints "THREE OK" when all hold.
'use strict';
const fs = require('fs');
const vm = require('vm');
const [dir, file, keys, bones] = process.argv.slice(2);
for (const f of ['build/three.min.js', 'examples/js/loaders/GLTFLoader.js'])
  vm.runInThisContext(fs.readFileSync(`${dir}/${f}`, 'utf8'), { filename: f });
const THREE = globalThis.THREE;
const bytes = fs.readFileSync(file);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
function fail(message) {
  console.error(`${file}: ${message}`);
  process.exit(1);
}
const finite = (array) => Array.prototype.every.call(array, Number.isFinite);
new THREE.GLTFLoader().parse(buffer, '', (gltf) => {
  const clip = gltf.animations.find((a) => a.name.startsWith('walk'));
  if (!clip) fail(`no walk among the animations ${gltf.animations.map((a) => a.name)}`);
  for (const t of clip.tracks) {
    if (t.times.length !== Number(keys)) fail(`track ${t.name} has ${t.times.length} keys, expected ${keys}`);
    if (!finite(t.times) || !finite(t.values)) fail(`track ${t.name} holds a NaN`);
  }
  const found = [];
  gltf.scene.traverse((o) => { if (o.isBone) found.push(o); });
  if (found.length !== Number(bones)) fail(`${found.length} bones, expected ${bones}`);
  const meshes = [];
  gltf.scene.traverse((o) => { if (o.isSkinnedMesh) meshes.push(o); });
  const mixer = new THREE.AnimationMixer(gltf.scene);
  mixer.clipAction(clip).play();
  const steps = 50;
  for (let i = 0; i <= steps; ++i) {
    mixer.setTime((clip.duration * i) / steps);
    gltf.scene.updateMatrixWorld(true);
    for (const b of found) if (!finite(b.matrixWorld.elements)) fail(`bone ${b.name} is NaN at ${i}/${steps} of the walk`);
    for (const m of meshes) {
      m.skeleton.update();
      if (!finite(m.skeleton.boneMatrices)) fail(`mesh ${m.name}'s bone matrices hold a NaN`);
    }
  }
  console.log(`${file}: ${found.length} bones, ${meshes.length} skinned mesh(es), walk of ${clip.tracks.length} tracks, ` +
              `${clip.duration.toFixed(3)} s`);
  console.log('THREE OK');
}, (e) => fail(`GLTFLoader: ${e.message || e}`));
