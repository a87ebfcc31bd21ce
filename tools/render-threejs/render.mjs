// Renders a .glb / .gltf with three.js (WebGL, GLTFLoader, AnimationMixer) in
// headless Chromium and saves a PNG screenshot: a client other than
// Heightface's own renderer, to show that the exported file looks right.
//
// usage: node render.mjs FILE OUT.png [--time SECONDS] [--width PX] [--height PX]
//                        [--chromium PATH] [--yaw DEGREES]
//                        [--camera STATS.json] [--unlit | --normals] [--compare APP.png]
// --camera: the view of a Heightface GUI run (its `--stats` file: the 3D
// view's size, the camera's view and projection and the face's pose), so the
// picture is the one the app drew; --unlit: the base colour texture alone (no
// lights, no tone mapping), as the app's `--view light=off`; --normals: the
// view-space normals as colours (n / 2 + 1/2), as the app's
// `--view shading=normals`, which shows every fold and flap; --compare: the
// app's screenshot of that run, compared with this render over the face
// (SSIM of the luminance, the silhouettes' overlap), printed with the rest.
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
  console.error('usage: node render.mjs FILE OUT.png [--time S] [--width PX] [--height PX] [--yaw DEG] ' +
    '[--camera STATS.json] [--unlit] [--compare APP.png]');
  process.exit(2);
}
const statsFile = opt('--camera', null);
const appView = statsFile ? JSON.parse(fs.readFileSync(statsFile, 'utf8')) : null;
if (appView && !appView.camera) {
  console.error(`${statsFile}: no "camera" (written by heightface --stats with a model loaded)`);
  process.exit(2);
}
const normals = args.includes('--normals');
const unlit = args.includes('--unlit') || normals;
const compareFile = opt('--compare', null);
if (compareFile && !appView) {
  console.error('--compare needs --camera (the stats of the same run)');
  process.exit(2);
}
const width = appView ? appView.camera.viewport[2] : Number(opt('--width', 1024));
const height = appView ? appView.camera.viewport[3] : Number(opt('--height', 768));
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
const UNLIT = ${unlit}, NORMALS = ${normals}, CAMERA = ${JSON.stringify(appView ? appView.camera : null)};
const COMPARE = ${compareFile ? "'/compare/" + encodeURIComponent(path.basename(compareFile)) + "'" : 'null'};

// The app's screenshot against this render: the view's rectangle cut out of
// the screenshot (GL's rectangle, origin bottom left), luminance SSIM (Wang
// et al. 2004: 11 x 11 Gaussian window, sigma 1.5, K1 0.01, K2 0.03) averaged
// over the face: the texels where either picture shows it (three.js: alpha;
// the app: not its background colour). Leaves the pictures side by side with
// their difference (x4) in window.__png.
async function compare() {
  const img = new Image();
  img.src = COMPARE;
  await img.decode();
  const [vx, vy, vw, vh] = CAMERA.viewport;
  const grab = (src, sx, sy) => {
    const c = document.createElement('canvas');
    c.width = W; c.height = H;
    const g = c.getContext('2d');
    g.drawImage(src, sx, sy, W, H, 0, 0, W, H);
    return g.getImageData(0, 0, W, H).data;
  };
  const app = grab(img, vx, img.height - (vy + vh));
  const ours = grab(renderer.domElement, 0, 0);
  const n = W * H, ya = new Float32Array(n), yb = new Float32Array(n), mask = new Uint8Array(n);
  const bg = [0.16 * 255, 0.17 * 255, 0.19 * 255];
  let inApp = 0, inOurs = 0, both = 0;
  for (let i = 0; i < n; ++i) {
    const a = app.subarray(4 * i, 4 * i + 3), b = ours.subarray(4 * i, 4 * i + 4);
    ya[i] = 0.299 * a[0] + 0.587 * a[1] + 0.114 * a[2];
    yb[i] = 0.299 * b[0] + 0.587 * b[1] + 0.114 * b[2];
    const fa = Math.abs(a[0] - bg[0]) + Math.abs(a[1] - bg[1]) + Math.abs(a[2] - bg[2]) > 6;
    const fb = b[3] > 127;
    mask[i] = fa || fb;
    inApp += fa; inOurs += fb; both += fa && fb;
  }
  // On the app's background colour where three.js drew nothing (its alpha).
  for (let i = 0; i < n; ++i) if (ours[4 * i + 3] < 255) {
    const t = ours[4 * i + 3] / 255;
    yb[i] = yb[i] * t + (0.299 * bg[0] + 0.587 * bg[1] + 0.114 * bg[2]) * (1 - t);
  }
  const blur = (src) => {
    const r = 5, w = [];
    let sum = 0;
    for (let k = -r; k <= r; ++k) { w.push(Math.exp(-k * k / (2 * 1.5 * 1.5))); sum += w[w.length - 1]; }
    for (let k = 0; k < w.length; ++k) w[k] /= sum;
    const tmp = new Float32Array(n), out = new Float32Array(n);
    for (let y = 0; y < H; ++y) for (let x = 0; x < W; ++x) {
      let s = 0;
      for (let k = -r; k <= r; ++k) s += w[k + r] * src[y * W + Math.min(W - 1, Math.max(0, x + k))];
      tmp[y * W + x] = s;
    }
    for (let y = 0; y < H; ++y) for (let x = 0; x < W; ++x) {
      let s = 0;
      for (let k = -r; k <= r; ++k) s += w[k + r] * tmp[Math.min(H - 1, Math.max(0, y + k)) * W + x];
      out[y * W + x] = s;
    }
    return out;
  };
  const mul = (p, q) => p.map((v, i) => v * q[i]);
  const ma = blur(ya), mb = blur(yb), saa = blur(mul(ya, ya)), sbb = blur(mul(yb, yb)), sab = blur(mul(ya, yb));
  const C1 = (0.01 * 255) ** 2, C2 = (0.03 * 255) ** 2;
  let ssim = 0, count = 0, diff = 0;
  const angles = [];
  for (let i = 0; i < n; ++i) {
    if (!mask[i]) continue;
    if (NORMALS) {
      // The angle between the two pictures' normals where both show the face.
      if (ours[4 * i + 3] > 127 && Math.abs(app[4 * i] - bg[0]) + Math.abs(app[4 * i + 1] - bg[1]) +
          Math.abs(app[4 * i + 2] - bg[2]) > 6) {
        const u = [0, 1, 2].map((k) => app[4 * i + k] / 127.5 - 1);
        const v = [0, 1, 2].map((k) => ours[4 * i + k] / 127.5 - 1);
        const d = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / Math.hypot(...u) / Math.hypot(...v);
        angles.push(Math.acos(Math.min(1, Math.max(-1, d))) * 180 / Math.PI);
      }
    }
    const va = saa[i] - ma[i] * ma[i], vb = sbb[i] - mb[i] * mb[i], cab = sab[i] - ma[i] * mb[i];
    ssim += ((2 * ma[i] * mb[i] + C1) * (2 * cab + C2)) / ((ma[i] ** 2 + mb[i] ** 2 + C1) * (va + vb + C2));
    diff += Math.abs(ya[i] - yb[i]);
    ++count;
  }
  window.__info.compare = {
    ssim: count ? ssim / count : 0, face_pixels: count,
    mean_abs_luma_diff: count ? diff / count : 0,
    silhouette_iou: both / Math.max(1, inApp + inOurs - both),
  };
  if (NORMALS) {
    angles.sort((p, q) => p - q);
    const at = (q) => angles.length ? angles[Math.min(angles.length - 1, Math.round(q * (angles.length - 1)))] : 0;
    Object.assign(window.__info.compare, {
      normal_angle_deg_median: at(0.5), normal_angle_deg_p99: at(0.99),
      share_above_30_deg: angles.filter((a) => a > 30).length / Math.max(1, angles.length),
    });
  }
  const c = document.createElement('canvas');
  c.width = 3 * W; c.height = H;
  const g = c.getContext('2d');
  g.drawImage(img, vx, img.height - (vy + vh), W, H, 0, 0, W, H);
  g.fillStyle = 'rgb(41,43,48)';
  g.fillRect(W, 0, W, H);
  g.drawImage(renderer.domElement, W, 0);
  const d = g.createImageData(W, H);
  for (let i = 0; i < n; ++i) {
    const v = Math.min(255, 4 * Math.abs(ya[i] - yb[i]));
    d.data[4 * i] = d.data[4 * i + 1] = d.data[4 * i + 2] = mask[i] ? v : 0;
    d.data[4 * i + 3] = 255;
  }
  g.putImageData(d, 2 * W, 0);
  window.__png = c.toDataURL('image/png');
}
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true, alpha: true });
renderer.setSize(W, H);
renderer.toneMapping = UNLIT ? THREE.NoToneMapping : THREE.ACESFilmicToneMapping;
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = UNLIT ? null : new THREE.Color(0x20242a);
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
  let face = null;
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    face = o;
    info.morphTargets = o.morphTargetInfluences?.length ?? 0;
    if (NORMALS) o.material = new THREE.MeshNormalMaterial({ side: THREE.DoubleSide });
    else if (UNLIT) o.material = new THREE.MeshBasicMaterial({ map: o.material.map, side: THREE.DoubleSide });
  });
  let cam;
  if (CAMERA) {
    // The app's camera: eye = view * pose * x for a point x in the model's
    // millimetres, the space of the face node's parent (the face node itself
    // may hold KHR_mesh_quantization's dequantization): x = parent^-1 * world.
    const m = (a) => new THREE.Matrix4().fromArray(a);
    cam = new THREE.PerspectiveCamera();
    cam.matrixAutoUpdate = false;
    cam.matrixWorldAutoUpdate = false;
    cam.matrixWorldInverse.copy(m(CAMERA.view).multiply(m(CAMERA.pose))
        .multiply(face.parent.matrixWorld.clone().invert()));
    cam.matrixWorld.copy(cam.matrixWorldInverse).invert();
    cam.projectionMatrix.fromArray(CAMERA.projection);
    cam.projectionMatrixInverse.copy(cam.projectionMatrix).invert();
  } else {
    const box = new THREE.Box3().setFromObject(gltf.scene, true);
    const c = box.getCenter(new THREE.Vector3()), s = box.getSize(new THREE.Vector3());
    const r = 0.5 * s.length();
    cam = new THREE.PerspectiveCamera(30, W / H, r / 100, r * 100);
    const a = ${yaw} * Math.PI / 180;
    const d = r / Math.sin(15 * Math.PI / 180) * 0.9;
    cam.position.set(c.x + d * Math.sin(a), c.y + 0.1 * d, c.z + d * Math.cos(a));
    cam.lookAt(c);
  }
  renderer.render(scene, cam);
  window.__info = info;
  if (COMPARE) compare().then(() => { window.__done = true; },
      (e) => { window.__error = String(e && e.message || e); });
  else window.__done = true;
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
    if (compareFile && u.pathname.startsWith('/compare/')) p = path.resolve(compareFile);
    if (!p || !fs.existsSync(p)) return route.fulfill({ status: 404, body: 'not found' });
    route.fulfill({ body: fs.readFileSync(p), contentType: types[path.extname(p)] ?? 'application/octet-stream' });
  });
  await page.goto('http://render.local/');
  await page.waitForFunction(() => window.__done || window.__error, null, { timeout: 120000 });
  const err = await page.evaluate(() => window.__error);
  if (err) throw new Error(`three.js could not load ${file}: ${err}`);
  const info = await page.evaluate(() => window.__info);
  const png = await page.evaluate(() => window.__png ?? null);
  if (png) fs.writeFileSync(out, Buffer.from(png.split(',')[1], 'base64'));
  else await page.screenshot({ path: out, omitBackground: unlit });
  console.log(JSON.stringify({ file, out, time, ...info }));
} finally {
  await browser.close();
}
