// Loads a glTF file with three.js's GLTFLoader (the loader of most web viewers, and the viewer's
// own three.js) in Node, and prints what a page would show: every object's name, the triangle
// count and the world position of named objects (three.js is y up, as glTF).
//   node three_load.mjs --modules viewer/node_modules --file F.glb --at head,target
import { readFileSync } from 'node:fs';

const arg = (k) => process.argv[process.argv.indexOf(k) + 1];
const modules = arg('--modules');
const { GLTFLoader } = await import(`${modules}/three/examples/jsm/loaders/GLTFLoader.js`);
const THREE = await import(`${modules}/three/build/three.module.js`);
const buf = readFileSync(arg('--file'));
const data = buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength);
new GLTFLoader().parse(
  data, '',
  (gltf) => {
    const names = [];
    let triangles = 0;
    gltf.scene.traverse((o) => {
      if (o.name) names.push(o.name);
      if (o.isMesh) triangles += (o.geometry.index ? o.geometry.index.count : o.geometry.attributes.position.count) / 3;
    });
    const at = {};
    for (const n of arg('--at').split(',')) {
      const o = gltf.scene.getObjectByName(n);
      if (o) at[n] = o.getWorldPosition(new THREE.Vector3()).toArray();
    }
    console.log(JSON.stringify({ names, triangles, at }));
  },
  (e) => {
    console.error(`three.js could not load it: ${e.message}`);
    process.exit(1);
  });
