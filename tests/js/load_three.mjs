// Loads a .glb or .gltf with three.js' GLTFLoader.parse under Node and prints
// what it found as one JSON object on stdout:
//   { "meshes": [ { "name", "vertices", "morphTargets", "targetNames": [...],
//                   "morphAttributes": [...], "hasMap", "mapWidth", "mapHeight" } ],
//     "animations": [ { "name", "duration", "tracks": [ { "name", "times" } ] } ] }
// usage: node load_three.mjs FILE
// Node has no DOM: images are decoded only as far as the PNG/JPEG header (size),
// and external files are read from disk, by stubbing three's ImageLoader and
// FileLoader. Exits 1 when three.js rejects the file.
import fs from 'node:fs';
import path from 'node:path';
import { resolveObjectURL } from 'node:buffer';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

globalThis.self = globalThis;

// Width and height from a PNG's IHDR or a JPEG's SOF marker; throws otherwise.
function imageSize(buf, what) {
  const png = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];
  if (png.every((b, i) => buf[i] === b)) {
    const dv = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
    return { width: dv.getUint32(16), height: dv.getUint32(20) };
  }
  if (buf[0] === 0xff && buf[1] === 0xd8) {
    let i = 2;
    while (i + 9 < buf.length) {
      if (buf[i] !== 0xff) break;
      const marker = buf[i + 1];
      const len = (buf[i + 2] << 8) | buf[i + 3];
      if (marker >= 0xc0 && marker <= 0xc2)
        return { height: (buf[i + 5] << 8) | buf[i + 6], width: (buf[i + 7] << 8) | buf[i + 8] };
      i += 2 + len;
    }
  }
  throw new Error(`image ${what} is neither PNG nor JPEG`);
}

async function bytesOf(url, baseDir) {
  if (url.startsWith('blob:')) {
    const blob = resolveObjectURL(url);
    if (!blob) throw new Error(`unknown blob ${url}`);
    return new Uint8Array(await blob.arrayBuffer());
  }
  if (url.startsWith('data:')) {
    const comma = url.indexOf(',');
    return new Uint8Array(Buffer.from(url.slice(comma + 1), 'base64'));
  }
  return new Uint8Array(fs.readFileSync(path.resolve(baseDir, decodeURIComponent(url))));
}

const file = process.argv[2];
if (!file) {
  console.error('usage: node load_three.mjs FILE');
  process.exit(2);
}
const baseDir = path.dirname(path.resolve(file));

THREE.ImageLoader.prototype.load = function (url, onLoad, onProgress, onError) {
  bytesOf(url, baseDir)
    .then((b) => onLoad({ ...imageSize(b, url), data: b }))
    .catch((e) => (onError ? onError(e) : console.error(e)));
};
THREE.FileLoader.prototype.load = function (url, onLoad, onProgress, onError) {
  bytesOf(url, baseDir)
    .then((b) => onLoad(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength)))
    .catch((e) => (onError ? onError(e) : console.error(e)));
};

const data = fs.readFileSync(file);
const buffer = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
const loader = new GLTFLoader();
loader.parse(
  buffer,
  baseDir + '/',
  (gltf) => {
    const meshes = [];
    gltf.scene.traverse((o) => {
      if (!o.isMesh) return;
      const g = o.geometry;
      const dict = o.morphTargetDictionary ?? {};
      const names = Object.keys(dict).sort((a, b) => dict[a] - dict[b]);
      const map = o.material?.map;
      meshes.push({
        name: o.name,
        vertices: g.attributes.position.count,
        morphTargets: o.morphTargetInfluences?.length ?? 0,
        targetNames: names,
        morphAttributes: Object.keys(g.morphAttributes),
        vertexColors: !!o.material?.vertexColors,
        hasMap: !!map,
        mapWidth: map?.image?.width ?? 0,
        mapHeight: map?.image?.height ?? 0,
      });
    });
    const animations = gltf.animations.map((a) => ({
      name: a.name,
      duration: a.duration,
      tracks: a.tracks.map((t) => ({ name: t.name, times: t.times.length })),
    }));
    console.log(JSON.stringify({ meshes, animations }));
  },
  (err) => {
    console.error(`three.js GLTFLoader rejected ${file}: ${err?.message ?? err}`);
    process.exit(1);
  }
);
