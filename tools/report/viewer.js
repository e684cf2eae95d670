// The 3D view: loads the three.js copied into the page from Blob URLs (its
// relative and bare imports rewritten to those URLs), decodes the scene and
// draws it.
const body = document.body;
const text = (id) => document.getElementById(id).textContent;
const blobUrl = (src) => URL.createObjectURL(new Blob([src], { type: 'text/javascript' }));
function rewriteImport(src, re, url, what) {
  let n = 0;
  const out = src.replace(re, (m, q) => { n += 1; return 'from ' + q + url + q; });
  if (n === 0) throw new Error('vendored three.js: no import of ' + what + ' to rewrite');
  return out;
}
const coreUrl = blobUrl(text('three-core'));
const threeUrl = blobUrl(rewriteImport(text('three-module'), /from\s*(['"])\.\/three\.core\.js\1/g, coreUrl, './three.core.js'));
const orbitUrl = blobUrl(rewriteImport(text('three-orbit'), /from\s*(['"])three\1/g, threeUrl, 'three'));
const THREE = await import(threeUrl);
const { OrbitControls } = await import(orbitUrl);

const data = JSON.parse(text('scene-data'));
const view = document.getElementById('view');
const s = data.voxel_size;

function decode(b64) {
  const bin = atob(b64);
  const u = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
  return u.buffer;
}
const raw = data.bits === 16 ? new Int16Array(decode(data.faces)) : new Int32Array(decode(data.faces));
const count = data.count;

// Corners of each face direction (-x, +x, -y, +y, -z, +z) on the unit cube,
// counter-clockwise seen from outside, so the free side is the front side.
const CORNERS = [
  [[0,0,0],[0,0,1],[0,1,1],[0,1,0]], [[1,0,0],[1,1,0],[1,1,1],[1,0,1]],
  [[0,0,0],[1,0,0],[1,0,1],[0,0,1]], [[0,1,0],[0,1,1],[1,1,1],[1,1,0]],
  [[0,0,0],[0,1,0],[1,1,0],[1,0,0]], [[0,0,1],[1,0,1],[1,1,1],[0,1,1]],
];
const SHADE = [0.80, 0.88, 0.72, 0.95, 0.62, 1.0];  // per direction, a fixed light
// Observed faces first, then unobserved: one geometry, two groups, two materials.
const order = new Uint32Array(count);
let nObs = 0;
for (let i = 0; i < count; i++) if (raw[4 * i + 3] & 8) order[nObs++] = i;
for (let i = 0, k = nObs; i < count; i++) if (!(raw[4 * i + 3] & 8)) order[k++] = i;
const pos = new Float32Array(count * 12), col = new Float32Array(count * 12);
const idx = count * 4 > 65535 ? new Uint32Array(count * 6) : new Uint16Array(count * 6);
const ox = data.origin[0], oy = data.origin[1], oz = data.origin[2];
let zMin = Infinity, zMax = -Infinity;
const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
for (let n = 0; n < count; n++) {
  const i = order[n], x = raw[4 * i], y = raw[4 * i + 1], z = raw[4 * i + 2], d = raw[4 * i + 3] & 7;
  const shade = SHADE[d] * (((x + y + z) & 1) ? 0.93 : 1.0);
  const c = CORNERS[d];
  for (let v = 0; v < 4; v++) {
    const p = 12 * n + 3 * v;
    pos[p] = (ox + x + c[v][0]) * s; pos[p + 1] = (oy + y + c[v][1]) * s; pos[p + 2] = (oz + z + c[v][2]) * s;
    col[p] = col[p + 1] = col[p + 2] = shade;
    for (let a = 0; a < 3; a++) { lo[a] = Math.min(lo[a], pos[p + a]); hi[a] = Math.max(hi[a], pos[p + a]); }
  }
  const q = 6 * n, b = 4 * n;
  idx[q] = b; idx[q + 1] = b + 1; idx[q + 2] = b + 2; idx[q + 3] = b; idx[q + 4] = b + 2; idx[q + 5] = b + 3;
}
const geometry = new THREE.BufferGeometry();
geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
geometry.setAttribute('color', new THREE.BufferAttribute(col, 3));
geometry.setIndex(new THREE.BufferAttribute(idx, 1));
geometry.addGroup(0, nObs * 6, 0);
geometry.addGroup(nObs * 6, (count - nObs) * 6, 1);
geometry.computeBoundingSphere();

const cut = new THREE.Plane(new THREE.Vector3(0, 0, -1), Infinity);  // keeps z <= cut
const faceMaterial = (hex) => new THREE.MeshBasicMaterial({ color: hex, vertexColors: true, side: THREE.FrontSide, clippingPlanes: [cut] });
const observedMat = faceMaterial(0x3faa5c), unobservedMat = faceMaterial(0xd4574a);
const scene = new THREE.Scene();
scene.background = new THREE.Color().setRGB(0xee / 255, 0xf1 / 255, 0xf5 / 255, THREE.SRGBColorSpace);
const faces = new THREE.Mesh(geometry, [observedMat, unobservedMat]);
scene.add(faces);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(-0.4, -0.7, 1.0);
scene.add(sun);

// Paths: a tube of cylinders per path, a ball at the start, a cube at the end.
const PALETTE = ['#1f5fd6', '#ff8c00', '#8e44ad', '#00a5b8', '#e84393', '#6d6a00', '#7b4a2a', '#3d3d3d'];
if (!(count > 0)) { for (let a = 0; a < 3; a++) { lo[a] = 0; hi[a] = 1; } }
for (const p of data.paths)
  for (let i = 0; i + 2 < p.points.length; i += 3)
    for (let a = 0; a < 3; a++) { lo[a] = Math.min(lo[a], p.points[i + a]); hi[a] = Math.max(hi[a], p.points[i + a]); }
zMin = lo[2]; zMax = hi[2];
const radius = Math.max(s * 0.35, 0.025, 0.003 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1]));
const unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 10, 1, true);
const pathGroups = [];
const legendPaths = document.getElementById('legend-paths');
data.paths.forEach((p, k) => {
  const colour = PALETTE[k % PALETTE.length];
  const material = new THREE.MeshLambertMaterial({ color: colour });
  // Where walls hide it, the path still shows faintly (drawn last, no depth test).
  const ghost = new THREE.MeshBasicMaterial({ color: colour, transparent: true, opacity: 0.3, depthTest: false, depthWrite: false });
  const group = new THREE.Group();
  const pts = [];
  for (let i = 0; i + 2 < p.points.length; i += 3) pts.push(new THREE.Vector3(p.points[i], p.points[i + 1], p.points[i + 2]));
  const segs = [];
  let length = 0;
  for (let i = 1; i < pts.length; i++) {
    const l = pts[i].distanceTo(pts[i - 1]);
    if (l > 1e-9) { segs.push([pts[i - 1], pts[i], l]); length += l; }
  }
  if (segs.length > 0) {
    const tubes = new THREE.InstancedMesh(unitCylinder, material, segs.length);
    const m = new THREE.Matrix4(), qt = new THREE.Quaternion(), up = new THREE.Vector3(0, 1, 0);
    segs.forEach(([a, b, l], i) => {
      const dir = new THREE.Vector3().subVectors(b, a).divideScalar(l);
      qt.setFromUnitVectors(up, dir);
      m.compose(new THREE.Vector3().addVectors(a, b).multiplyScalar(0.5), qt, new THREE.Vector3(radius, l, radius));
      tubes.setMatrixAt(i, m);
    });
    const hidden = new THREE.InstancedMesh(unitCylinder, ghost, segs.length);
    hidden.instanceMatrix = tubes.instanceMatrix;
    hidden.renderOrder = 1;
    group.add(tubes, hidden);
  }
  if (pts.length > 0) {
    const start = new THREE.Mesh(new THREE.SphereGeometry(radius * 3, 16, 12), material);
    start.position.copy(pts[0]);
    const end = new THREE.Mesh(new THREE.BoxGeometry(radius * 5, radius * 5, radius * 5), material);
    end.position.copy(pts[pts.length - 1]);
    group.add(start, end);
  }
  scene.add(group);
  pathGroups.push(group);
  const label = document.createElement('label');
  const box = document.createElement('input');
  box.type = 'checkbox'; box.checked = true;
  box.addEventListener('change', () => { group.visible = box.checked; render(); });
  const sw = document.createElement('span');
  sw.className = 'sw'; sw.style.background = colour;
  label.append(box, sw, document.createTextNode(p.name + ' (' + length.toFixed(1) + ' m, ' + pts.length + ' states)'));
  legendPaths.append(label);
});

// Camera: oblique, from the south-west and above, the whole world in view.
const centre = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
const span = Math.max(0.5, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
const camera = new THREE.PerspectiveCamera(40, 1, span / 200, span * 20);
camera.up.set(0, 0, 1);
const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.localClippingEnabled = true;
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.prepend(renderer.domElement);
const controls = new OrbitControls(camera, renderer.domElement);
// Fits the box lo..hi in the view: moves the camera along its direction
// until the corners' projections span 85 % of the view.
// A world taller than half its width (a statue, a tower) is seen from
// lower down, so that its sides and not its floor fill the view.
const tall = hi[2] - lo[2] > 0.5 * Math.max(hi[0] - lo[0], hi[1] - lo[1]);
function home(top) {
  const oblique = tall ? new THREE.Vector3(-0.3, -0.9, 0.45) : new THREE.Vector3(-0.3, -0.75, 1.25);
  const dir = (top ? new THREE.Vector3(0, -0.001, 1) : oblique).normalize();
  const corners = [];
  for (let k = 0; k < 8; k++) corners.push(new THREE.Vector3(k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]));
  let dist = span / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
  controls.target.copy(centre);
  for (let it = 0; it < 8; it++) {
    camera.position.copy(centre).addScaledVector(dir, dist);
    camera.lookAt(centre);
    camera.updateMatrixWorld();
    let extent = 0;
    for (const c of corners) {
      const v = c.clone().project(camera);
      extent = Math.max(extent, Math.abs(v.x), Math.abs(v.y));
    }
    dist *= Math.min(2, Math.max(0.5, extent / 0.85));
  }
  camera.position.copy(centre).addScaledVector(dir, dist);
  controls.update();
  render();
}
let frames = 0;
function render() {
  renderer.render(scene, camera);
  frames += 1;
  body.setAttribute('data-frames-drawn', String(frames));
}
function resize() {
  const w = Math.max(1, view.clientWidth), h = Math.max(1, view.clientHeight);
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  render();
}
controls.addEventListener('change', render);
new ResizeObserver(resize).observe(view);

// Controls panel.
const pct = count ? (100 * nObs / count).toFixed(1) : '0.0';
document.getElementById('n-observed').textContent = nObs.toLocaleString('en') + ' (' + pct + ' %)';
document.getElementById('n-unobserved').textContent = (count - nObs).toLocaleString('en');
const bind = (id, f) => document.getElementById(id).addEventListener('change', (e) => { f(e.target); render(); });
bind('show-observed', (e) => { observedMat.visible = e.checked; });
bind('show-unobserved', (e) => { unobservedMat.visible = e.checked; });
bind('cull', (e) => { observedMat.side = unobservedMat.side = e.checked ? THREE.FrontSide : THREE.DoubleSide; observedMat.needsUpdate = unobservedMat.needsUpdate = true; });
const slider = document.getElementById('cut');
const cutLabel = document.getElementById('cut-value');
slider.min = String(zMin); slider.max = String(zMax + s); slider.step = String(s); slider.value = slider.max;
function setCut(z) {
  slider.value = String(z);
  const top = Number(slider.value) >= Number(slider.max) - 1e-9;
  cut.constant = top ? Infinity : Number(slider.value) - 1e-4;
  cutLabel.textContent = top ? 'none' : Number(slider.value).toFixed(2) + ' m';
  render();
}
slider.addEventListener('input', () => setCut(Number(slider.value)));
document.getElementById('hide-ceiling').addEventListener('click', () => setCut(zMax - 2 * s));
document.getElementById('show-all').addEventListener('click', () => setCut(zMax + s));
document.getElementById('view-home').addEventListener('click', () => home(false));
document.getElementById('view-top').addEventListener('click', () => home(true));

resize();
home(false);

// Self-check for people and tests: how much of the first frame differs
// from the background (a small copy through a 2D canvas: no WebGL readback).
const probe = document.createElement('canvas');
probe.width = 256;
probe.height = Math.max(1, Math.round(256 * renderer.domElement.height / renderer.domElement.width));
const ctx = probe.getContext('2d', { willReadFrequently: true });
ctx.drawImage(renderer.domElement, 0, 0, probe.width, probe.height);
const px = ctx.getImageData(0, 0, probe.width, probe.height).data;
const bg = [0xee, 0xf1, 0xf5];
let lit = 0;
for (let i = 0; i < px.length; i += 4)
  if (Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]) > 24) lit += 1;
body.setAttribute('data-lit-percent', (100 * lit / (probe.width * probe.height)).toFixed(1));
const external = () => performance.getEntriesByType('resource').filter((r) => !/^(data|blob):/.test(r.name)).map((r) => r.name);
body.setAttribute('data-external-requests', String(external().length));
if (body.getAttribute('data-report-status') !== 'error') body.setAttribute('data-report-status', lit > 0 ? 'drawn' : 'blank');
setTimeout(() => body.setAttribute('data-external-requests', String(external().length)), 500);
