// Renders a .glb / .gltf with three.js (WebGL, GLTFLoader, AnimationMixer) in
// headless Chromium and saves a PNG screenshot: a client other than
// Heightface's own renderer, to show that the exported file looks right.
//
// usage: node render.mjs FILE OUT.png [--time SECONDS] [--width PX] [--height PX]
//                        [--chromium PATH] [--yaw DEGREES]
// Needs Debian's chromium (apt-get install chromium) and `npm ci` here.
// The page and the files are served from memory through Playwright's request
// interception: nothing listens on the network.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const opt = (name, def) => {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : def;
};
const positional = args.filter((a, i) => !a.startsWith('--') && !(i > 0 && args[i - 1].startsWith('--')));
const [file, out] = positional;
if (!file || !out) {
  console.error('usage: node render.mjs FILE OUT.png [--time S] [--width PX] [--height PX] [--yaw DEG]');
  process.exit(2);
}
const width = Number(opt('--width', 1024));
const height = Number(opt('--height', 768));
const time = Number(opt('--time', 0));
const yaw = Number(opt('--yaw', 25));
const exe = opt('--chromium', '/usr/bin/chromium');
const assetDir = path.dirname(path.resolve(file));
const assetName = path.basename(file);
const threeDir = path.join(here, 'node_modules', 'three');

const page_html = `<!doctype html><html><head><meta charset="utf-8">
<style>html,body{margin:0;background:#20242a;overflow:hidden}</style>
<script type="importmap">{"imports":{"three":"/three/build/three.module.js","three/addons/":"/three/examples/jsm/"}}</script>
</head><body><script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
const W = ${width}, H = ${height};
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setSize(W, H);
renderer.toneMapping = THREE.ACESFilmicToneMapping;
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x20242a);
scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.6));
const key = new THREE.DirectionalLight(0xffffff, 2.2);
key.position.set(1, 1.2, 2);
scene.add(key);
const rim = new THREE.DirectionalLight(0x99bbff, 0.8);
rim.position.set(-2, 0.5, -1);
scene.add(rim);
new GLTFLoader().setMeshoptDecoder(MeshoptDecoder).load('/asset/${encodeURIComponent(assetName)}', (gltf) => {
  scene.add(gltf.scene);
  let info = { morphTargets: 0, animations: gltf.animations.map((a) => [a.name, a.duration]) };
  if (gltf.animations.length) {
    const mixer = new THREE.AnimationMixer(gltf.scene);
    for (const clip of gltf.animations) mixer.clipAction(clip).play();
    mixer.setTime(${time});
  }
  gltf.scene.updateMatrixWorld(true);
  gltf.scene.traverse((o) => { if (o.isMesh) info.morphTargets = o.morphTargetInfluences?.length ?? 0; });
  const box = new THREE.Box3().setFromObject(gltf.scene, true);
  const c = box.getCenter(new THREE.Vector3()), s = box.getSize(new THREE.Vector3());
  const r = 0.5 * s.length();
  const cam = new THREE.PerspectiveCamera(30, W / H, r / 100, r * 100);
  const a = ${yaw} * Math.PI / 180;
  const d = r / Math.sin(15 * Math.PI / 180) * 0.9;
  cam.position.set(c.x + d * Math.sin(a), c.y + 0.1 * d, c.z + d * Math.cos(a));
  cam.lookAt(c);
  renderer.render(scene, cam);
  window.__info = info;
  window.__done = true;
}, undefined, (e) => { window.__error = String(e && e.message || e); });
</script></body></html>`;

const types = { '.js': 'text/javascript', '.glb': 'model/gltf-binary', '.gltf': 'model/gltf+json',
  '.bin': 'application/octet-stream', '.png': 'image/png', '.jpg': 'image/jpeg' };
const browser = await chromium.launch({
  executablePath: exe,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--use-gl=angle', '--use-angle=swiftshader',
         '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
try {
  const page = await browser.newPage({ viewport: { width, height } });
  page.on('console', (m) => console.error(`[page] ${m.text()}`));
  page.on('pageerror', (e) => console.error(`[page error] ${e.message}`));
  await page.route('http://render.local/**', async (route) => {
    const u = new URL(route.request().url());
    let p = null;
    if (u.pathname === '/') return route.fulfill({ body: page_html, contentType: 'text/html' });
    if (u.pathname.startsWith('/three/')) p = path.join(threeDir, u.pathname.slice(7));
    if (u.pathname.startsWith('/asset/')) p = path.join(assetDir, decodeURIComponent(u.pathname.slice(7)));
    if (!p || !fs.existsSync(p)) return route.fulfill({ status: 404, body: 'not found' });
    route.fulfill({ body: fs.readFileSync(p), contentType: types[path.extname(p)] ?? 'application/octet-stream' });
  });
  await page.goto('http://render.local/');
  await page.waitForFunction(() => window.__done || window.__error, null, { timeout: 120000 });
  const err = await page.evaluate(() => window.__error);
  if (err) throw new Error(`three.js could not load ${file}: ${err}`);
  const info = await page.evaluate(() => window.__info);
  await page.screenshot({ path: out });
  console.log(JSON.stringify({ file, out, time, ...info }));
} finally {
  await browser.close();
}
