// @brief The gears viewer: loads an animated .glb written by `gears export` and plays it.
//
// Objects and markers animate through three's AnimationMixer. Hands are morph-target meshes
// with one target per frame (docs/VIEWER.md); instead of letting the GPU blend hundreds of
// targets, the viewer writes the frame's vertices into the position attribute itself, which
// is exact, works for any number of frames and keeps the shader simple. A hand exported as a
// rig (`gears export --rig`) is a skinned mesh: the mixer turns its joints and three skins it.
//
// URL parameters: file=URL of the .glb, frame=N (start paused at frame N), ui=0 (canvas only,
// for `gears render`), view=close (each frame shown paused is a close-up of that frame). A
// debug hook, window.gearsViewer, lets tests and the renderer drive it.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import './style.css';

const params = new URLSearchParams(window.location.search);
const showUi = params.get('ui') !== '0';
const closeUp = params.get('view') === 'close';
const $ = (id) => document.getElementById(id);

// ---------------------------------------------------------------------------------------------
// Renderer, camera, lights.
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(showUi ? window.devicePixelRatio : 1);
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.prepend(renderer.domElement);

const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf2f2f0);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a80, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
sun.position.set(1, 2, 1.5);
scene.add(sun);
/// The floor: 5 cm squares (a sense of scale), remade under the content by placeGrid().
const kGridSpacing = 0.05;
let grid = new THREE.GridHelper(2, 2 / kGridSpacing, 0xbbbbbb, 0xdddddd);
scene.add(grid);

/// A square of grid under the content, centred below it and 3 content radii wide: it ends
/// before it reaches under the camera (about 2.5 radii out): headless pictures (the software
/// renderer) left out the lines of a larger grid that ran under the camera.
function placeGrid(center, radius, floorY) {
  const cells = Math.max(4, 2 * Math.ceil((1.5 * radius) / kGridSpacing));
  scene.remove(grid);
  grid.geometry.dispose();
  grid = new THREE.GridHelper(cells * kGridSpacing, cells, 0xbbbbbb, 0xdddddd);
  // On a whole cell, so that the lines stay at multiples of 5 cm in the world.
  const snap = (v) => Math.round(v / kGridSpacing) * kGridSpacing;
  grid.position.set(snap(center.x), floorY, snap(center.z));
  scene.add(grid);
}

const camera = new THREE.PerspectiveCamera(40, window.innerWidth / window.innerHeight, 0.005, 50);
camera.position.set(0.4, 0.4, 0.6);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = false;
controls.addEventListener('change', () => render());

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  render();
});

// ---------------------------------------------------------------------------------------------
// State of the loaded file.
const state = {
  root: null, // the glTF scene
  mixer: null,
  action: null, // the clip's, played once
  fps: 30,
  numFrames: 1,
  time: 0, // seconds
  playing: false,
  speed: 1,
  hands: [], // {name, mesh, base: Float32Array, deltas: Float32Array[] (frame k ≥ 1), linear} or {name, mesh, rig: true}
  markers: [], // {name, group}
  objects: [], // {name, mesh, contact: {indices, values} | null}
  figures: {}, // name → per-frame values
  heatmap: true,
  viewDirection: null, // the clip's, set by frameCamera(); the close-ups look along it too
};

function frameAt(time) {
  return Math.min(state.numFrames - 1, Math.max(0, Math.round(time * state.fps)));
}

function render() {
  renderer.render(scene, camera);
}

// ---------------------------------------------------------------------------------------------
// Per-frame update.
function applyTime(time) {
  const last = (state.numFrames - 1) / state.fps;
  state.time = Math.min(Math.max(time, 0), last);
  if (state.mixer) {
    state.action.reset(); // a finished action holds still until reset
    state.mixer.setTime(state.time);
  }
  const f = state.time * state.fps;
  for (const hand of state.hands) updateHand(hand, f);
  const frame = frameAt(state.time);
  for (const obj of state.objects) updateContact(obj, frame);
  updateReadout(frame);
}

function updateHand(hand, f) {
  if (hand.rig) return; // the mixer has posed its joints
  const pos = hand.mesh.geometry.attributes.position;
  const out = pos.array;
  let k0 = Math.floor(f + 1e-6);
  let a = hand.linear ? f - k0 : 0;
  if (k0 >= state.numFrames - 1) {
    k0 = state.numFrames - 1;
    a = 0;
  }
  const d0 = k0 > 0 ? hand.deltas[k0 - 1] : null;
  const d1 = a > 0 ? hand.deltas[k0] : null;
  for (let i = 0; i < out.length; i++) {
    let v = hand.base[i];
    if (d0) v += (1 - a) * d0[i];
    if (d1) v += a * d1[i];
    out[i] = v;
  }
  pos.needsUpdate = true;
  hand.mesh.geometry.computeVertexNormals();
  hand.mesh.geometry.computeBoundingBox();
  hand.mesh.geometry.computeBoundingSphere();
}

const white = new THREE.Color(1, 1, 1);
const hot = new THREE.Color(0.9, 0.05, 0.05);
const warm = new THREE.Color(1.0, 0.75, 0.1);
function heat(v, out) {
  // white → yellow → red as contact goes 0 → 1.
  if (v < 0.5) return out.copy(white).lerp(warm, v * 2);
  return out.copy(warm).lerp(hot, (v - 0.5) * 2);
}

function updateContact(obj, frame) {
  if (!obj.contact) return;
  const col = obj.mesh.geometry.attributes.color;
  col.array.fill(1);
  if (state.heatmap) {
    const c = new THREE.Color();
    const idx = obj.contact.indices[frame] || [];
    const val = obj.contact.values[frame] || [];
    for (let i = 0; i < idx.length; i++) {
      heat(Math.min(1, Math.max(0, val[i])), c);
      col.setXYZ(idx[i], c.r, c.g, c.b);
    }
  }
  col.needsUpdate = true;
}

function updateReadout(frame) {
  $('timeline').value = String(frame);
  $('frame-label').textContent = `${frame} / ${state.numFrames - 1}`;
  const lines = Object.entries(state.figures).map(([name, values]) => {
    const v = values[frame];
    const text = typeof v === 'number' ? v.toFixed(2) : '–';
    return `<div>${escapeHtml(name.replace(/_/g, ' '))}: <b>${text}</b></div>`;
  });
  $('figures').innerHTML = lines.join('');
}

function escapeHtml(s) {
  return s.replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);
}

// ---------------------------------------------------------------------------------------------
// Loading.
function clear() {
  if (state.root) scene.remove(state.root);
  Object.assign(state, {
    root: null, mixer: null, action: null, hands: [], markers: [], objects: [], figures: {},
  });
}

function setup(gltf) {
  clear();
  const root = gltf.scene;
  const info = (root.userData && root.userData.gears) || {};
  state.fps = info.fps || 30;
  state.figures = info.figures || {};
  state.root = root;

  const json = gltf.parser.json;
  root.traverse((node) => {
    const g = node.userData && node.userData.gears;
    if (!g) return;
    if (g.role === 'hand') state.hands.push(makeHand(node, g, json));
    else if (g.role === 'markers') state.markers.push({ name: g.name, group: node });
    else if (g.role === 'object') state.objects.push(makeObject(node, g));
  });

  let numFrames = info.num_frames || 1;
  const clip = gltf.animations[0];
  if (clip) {
    // Hands are posed by updateHand; drop their weight tracks from the mixer.
    clip.tracks = clip.tracks.filter((t) => !t.name.endsWith('.morphTargetInfluences'));
    state.mixer = new THREE.AnimationMixer(root);
    // Played once and held at its end: looping, the mixer wraps the last frame's time to 0 and
    // shows the first frame's objects and joints there. applyTime restarts it for every time.
    state.action = state.mixer.clipAction(clip);
    state.action.setLoop(THREE.LoopOnce, 1);
    state.action.clampWhenFinished = true;
    state.action.play();
    if (!info.num_frames) numFrames = Math.round(clip.duration * state.fps) + 1;
  }
  state.numFrames = numFrames;
  scene.add(root);

  $('title').textContent = params.get('file') || 'dropped file';
  $('timeline').max = String(numFrames - 1);
  buildToggles();
  state.time = 0;
  frameCamera();
  $('drop-hint').hidden = true;
  if (showUi) {
    $('panel').hidden = false;
    $('controls').hidden = false;
  }
}

function makeHand(mesh, g, json) {
  if (g.rig) {
    // Skinned: its bounds move with the joints, so three's culling by the rest pose's bounds
    // would hide it; it is always drawn.
    mesh.frustumCulled = false;
    return { name: g.name, mesh, rig: true };
  }
  const geom = mesh.geometry;
  const targets = (geom.morphAttributes && geom.morphAttributes.position) || [];
  const deltas = targets.map((t) => Float32Array.from(t.array));
  // Own the vertex data, and remove the morph targets from the GPU path (see the top).
  geom.morphAttributes = {};
  mesh.updateMorphTargets();
  const pos = geom.attributes.position;
  pos.setUsage(THREE.DynamicDrawUsage);
  const nodeIndex = json.nodes.findIndex((n) => n.name === g.name && n.mesh !== undefined);
  let linear = true;
  for (const anim of json.animations || []) {
    for (const ch of anim.channels) {
      if (ch.target.node === nodeIndex && ch.target.path === 'weights') {
        linear = (anim.samplers[ch.sampler].interpolation || 'LINEAR') === 'LINEAR';
      }
    }
  }
  return { name: g.name, mesh, base: Float32Array.from(pos.array), deltas, linear };
}

function makeObject(mesh, g) {
  let contact = null;
  if (g.contact && mesh.isMesh) {
    contact = g.contact;
    const n = mesh.geometry.attributes.position.count;
    mesh.geometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(n * 3).fill(1), 3));
    mesh.material.vertexColors = true;
    mesh.material.needsUpdate = true;
  }
  return { name: g.name, mesh, contact };
}

function buildToggles() {
  const box = $('toggles');
  box.innerHTML = '';
  const add = (label, color, checked, onChange) => {
    const el = document.createElement('label');
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.checked = checked;
    input.addEventListener('change', () => {
      onChange(input.checked);
      render();
    });
    el.append(input);
    if (color) {
      const sw = document.createElement('span');
      sw.className = 'swatch';
      sw.style.background = `#${color.getHexString()}`;
      el.append(sw);
    }
    el.append(label);
    box.append(el);
  };
  for (const h of state.hands) add(h.name, h.mesh.material.color, true, (on) => (h.mesh.visible = on));
  for (const m of state.markers) add(`${m.name} (markers)`, null, true, (on) => (m.group.visible = on));
  if (state.objects.some((o) => o.contact)) {
    add('contact heat map', null, state.heatmap, (on) => {
      state.heatmap = on;
      applyTime(state.time);
    });
  }
}

/// World-space boxes of the content's meshes at the current frame (with the frame's vertices,
/// not the base geometry's), the empty ones left out.
function meshBoxes() {
  state.root.updateMatrixWorld(true);
  const boxes = [];
  state.root.traverse((o) => {
    if (!o.isMesh) return;
    const b = new THREE.Box3().setFromObject(o, true);  // true: from the vertices
    if (!b.isEmpty()) boxes.push(b);
  });
  return boxes;
}

/// The eight corners of a box, as new vectors.
function boxCorners(box) {
  const corners = [];
  for (let c = 0; c < 8; ++c) {
    corners.push(new THREE.Vector3(c & 1 ? box.max.x : box.min.x, c & 2 ? box.max.y : box.min.y,
                                   c & 4 ? box.max.z : box.min.z));
  }
  return corners;
}

/// The smallest distance from `center` along `dir` at which a camera looking back at `center`
/// sees every corner of `box`: a corner at offset q lies at depth dist − q·dir and must be
/// within tan(fov/2) of it, vertically and (with the aspect ratio) horizontally. Tighter than
/// the box's bounding sphere, which leaves most of a picture empty when the hand travels far.
function fittingDistance(box, center, dir) {
  const up0 = new THREE.Vector3(0, 1, 0);
  const right = new THREE.Vector3().crossVectors(up0, dir).normalize();
  const up = new THREE.Vector3().crossVectors(dir, right);
  const tanV = Math.tan(THREE.MathUtils.degToRad(camera.fov / 2));
  const tanH = tanV * camera.aspect;
  let dist = 0;
  for (const corner of boxCorners(box)) {
    const q = corner.sub(center);
    const depth = q.dot(dir);
    dist = Math.max(dist, depth + Math.abs(q.dot(up)) / tanV, depth + Math.abs(q.dot(right)) / tanH);
  }
  return dist;
}

/// The default view: from the front right, above.
const kViewDirection = new THREE.Vector3(0.55, 0.45, 0.7).normalize();

/// The view direction for content whose meshes have the given centres (over the clip): the
/// default's elevation, turned about the vertical to look across the main horizontal
/// direction of travel (the centres' principal axis), so that a reach and a carry run across
/// the picture rather than away from the camera. Content that hardly travels, or travels
/// as much one way as the other, keeps the default.
function viewDirection(centres) {
  if (centres.length < 2) return kViewDirection.clone();
  let mx = 0, mz = 0;
  for (const c of centres) (mx += c.x / centres.length), (mz += c.z / centres.length);
  let sxx = 0, sxz = 0, szz = 0;
  for (const c of centres) {
    const dx = c.x - mx, dz = c.z - mz;
    (sxx += dx * dx), (sxz += dx * dz), (szz += dz * dz);
  }
  // The 2 × 2 covariance's eigenvalues and its major axis.
  const half = (sxx + szz) / 2, diff = Math.hypot((sxx - szz) / 2, sxz);
  const major = half + diff, minor = half - diff;
  const spread = Math.sqrt(major / centres.length);
  if (spread < 0.03 || major < 2 * minor) return kViewDirection.clone();
  const angle = 0.5 * Math.atan2(2 * sxz, sxx - szz);
  const across = new THREE.Vector2(-Math.sin(angle), Math.cos(angle));  // ⊥ (cos, sin)
  const def = new THREE.Vector2(kViewDirection.x, kViewDirection.z);
  if (across.dot(def) < 0) across.negate();
  across.multiplyScalar(def.length());
  return new THREE.Vector3(across.x, kViewDirection.y, across.y).normalize();
}

/// Fits the camera to the content over the whole clip (first, middle and last frame), so that
/// every frame of a render is seen from the same place; the clip's view direction is kept for
/// the close-ups of frameCameraOnFrame.
function frameCamera() {
  const box = new THREE.Box3();
  const centres = [];
  const time = state.time;
  for (const k of [0, Math.floor((state.numFrames - 1) / 2), state.numFrames - 1]) {
    applyTime(k / state.fps);
    for (const b of meshBoxes()) {
      box.union(b);
      centres.push(b.getCenter(new THREE.Vector3()));
    }
  }
  applyTime(time);
  state.viewDirection = viewDirection(centres);
  placeCamera(box);
}

/// A close-up of the current frame: the camera fitted to its meshes alone (the hand and the
/// object it holds fill the picture), from the clip's view direction. Key f; view=close in
/// the URL (and `gears render --view close`) does it for every frame shown.
function frameCameraOnFrame() {
  const box = new THREE.Box3();
  for (const b of meshBoxes()) box.union(b);
  placeCamera(box);
}

/// Puts the camera where it sees all of `box` from state.viewDirection, and the floor under it.
function placeCamera(box) {
  if (box.isEmpty()) return;
  const center = box.getCenter(new THREE.Vector3());
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 0.02);
  const dir = state.viewDirection;
  const dist = Math.max(fittingDistance(box, center, dir), 0.05) * 1.08;
  camera.position.copy(center).addScaledVector(dir, dist);
  camera.near = dist / 100;
  camera.far = dist * 10;
  camera.updateProjectionMatrix();
  controls.target.copy(center);
  controls.update();
  placeGrid(center, radius, box.min.y);
}

function showError(text) {
  const m = $('message');
  m.textContent = text;
  m.hidden = false;
  $('drop-hint').hidden = true;
  hook.error = text;
}

const loader = new GLTFLoader();
function loadUrl(url) {
  return new Promise((resolve) => {
    loader.load(
      url,
      (gltf) => resolve(gltf),
      undefined,
      (err) => {
        showError(`cannot load ${url}: ${err.message || err}`);
        resolve(null);
      },
    );
  });
}
function loadBuffer(buffer, name) {
  return new Promise((resolve) => {
    loader.parse(buffer, '', resolve, (err) => {
      showError(`cannot read ${name}: ${err.message || err}`);
      resolve(null);
    });
  });
}

// ---------------------------------------------------------------------------------------------
// Controls.
function setPlaying(on) {
  state.playing = on && state.numFrames > 1;
  $('play').textContent = state.playing ? 'pause' : 'play';
  lastTick = performance.now();
}
function step(delta) {
  setPlaying(false);
  applyTime((frameAt(state.time) + delta) / state.fps);
  render();
}
$('play').addEventListener('click', () => setPlaying(!state.playing));
$('step-back').addEventListener('click', () => step(-1));
$('step-fwd').addEventListener('click', () => step(1));
$('timeline').addEventListener('input', (e) => {
  setPlaying(false);
  applyTime(Number(e.target.value) / state.fps);
  render();
});
$('speed').addEventListener('change', (e) => (state.speed = Number(e.target.value)));
$('fit-frame').addEventListener('click', () => (frameCameraOnFrame(), render()));
$('fit-clip').addEventListener('click', () => (frameCamera(), render()));
window.addEventListener('keydown', (e) => {
  if (e.target.tagName === 'INPUT' && e.target.type !== 'checkbox') return;
  if (e.key === ' ') setPlaying(!state.playing);
  else if (e.key === 'ArrowLeft') step(-1);
  else if (e.key === 'ArrowRight') step(1);
  else if (e.key === 'f') $('fit-frame').click();
  else if (e.key === 'c') $('fit-clip').click();
  else return;
  e.preventDefault();
});

// Drag and drop.
window.addEventListener('dragover', (e) => {
  e.preventDefault();
  document.body.classList.add('dragging');
});
window.addEventListener('dragleave', () => document.body.classList.remove('dragging'));
window.addEventListener('drop', async (e) => {
  e.preventDefault();
  document.body.classList.remove('dragging');
  const file = e.dataTransfer.files[0];
  if (!file) return;
  $('message').hidden = true;
  const gltf = await loadBuffer(await file.arrayBuffer(), file.name);
  if (gltf) {
    setup(gltf);
    setPlaying(true);
    render();
  }
});

let lastTick = performance.now();
function tick(now) {
  if (state.playing) {
    const last = (state.numFrames - 1) / state.fps;
    let t = state.time + ((now - lastTick) / 1000) * state.speed;
    if (t > last) t = 0; // loop
    applyTime(t);
    render();
  }
  lastTick = now;
  requestAnimationFrame(tick);
}

// ---------------------------------------------------------------------------------------------
// Debug hook for tests and `gears render`.
const hook = {
  ready: false,
  error: null,
  get numFrames() {
    return state.numFrames;
  },
  get fps() {
    return state.fps;
  },
  get frame() {
    return frameAt(state.time);
  },
  get playing() {
    return state.playing;
  },
  hands: () => state.hands.map((h) => h.name),
  objects: () => state.objects.map((o) => o.name),
  markers: () => state.markers.map((m) => m.name),
  figures: () => state.figures,
  /// Shows frame n (paused) and renders it before returning.
  setFrame(n) {
    setPlaying(false);
    applyTime(n / state.fps);
    if (closeUp) frameCameraOnFrame();
    render();
    return frameAt(state.time);
  },
  play: () => setPlaying(true),
  pause: () => setPlaying(false),
  /// Where the content of the current frame is in the picture: the rectangle around its
  /// meshes' box corners in normalised device coordinates, {min: [x, y], max: [x, y]} (in view
  /// while within [−1, 1]).
  screenRect() {
    camera.updateMatrixWorld(true);
    const rect = { min: [Infinity, Infinity], max: [-Infinity, -Infinity] };
    for (const b of meshBoxes()) {
      for (const p of boxCorners(b)) {
        p.project(camera);
        rect.min = [Math.min(rect.min[0], p.x), Math.min(rect.min[1], p.y)];
        rect.max = [Math.max(rect.max[0], p.x), Math.max(rect.max[1], p.y)];
      }
    }
    return rect;
  },
  /// World-space bounding box of a hand at the current frame: {min: [x,y,z], max: [x,y,z]}.
  handBox(name) {
    const h = state.hands.find((x) => x.name === name);
    if (!h) return null;
    state.root.updateMatrixWorld(true); // a rig's joints too
    const b = new THREE.Box3().setFromObject(h.mesh, true);
    return { min: b.min.toArray(), max: b.max.toArray() };
  },
  /// World-space position of vertex i of a hand at the current frame.
  handVertex(name, i) {
    const h = state.hands.find((x) => x.name === name);
    if (!h) return null;
    state.root.updateMatrixWorld(true); // a rig's joints too
    // A skinned mesh's vertex as its joints place it; a morph hand's is its attribute's.
    const v = h.mesh.getVertexPosition(i, new THREE.Vector3());
    return v.applyMatrix4(h.mesh.matrixWorld).toArray();
  },
  /// World-space position of an object's origin at the current frame.
  objectPosition(name) {
    const o = state.objects.find((x) => x.name === name);
    if (!o) return null;
    o.mesh.updateMatrixWorld(true);
    return new THREE.Vector3().setFromMatrixPosition(o.mesh.matrixWorld).toArray();
  },
  /// Vertex colour of an object's vertex i (the contact heat map), [r, g, b].
  objectColor(name, i) {
    const o = state.objects.find((x) => x.name === name);
    const col = o && o.mesh.geometry.attributes.color;
    return col ? [col.getX(i), col.getY(i), col.getZ(i)] : null;
  },
  setVisible(name, on) {
    const h = state.hands.find((x) => x.name === name);
    const m = state.markers.find((x) => x.name === name);
    (h ? h.mesh : m ? m.group : { visible: 0 }).visible = on;
    render();
  },
};
window.gearsViewer = hook;

// ---------------------------------------------------------------------------------------------
// Start.
(async () => {
  const file = params.get('file');
  if (file) {
    const gltf = await loadUrl(file);
    if (gltf) {
      setup(gltf);
      const frame = params.get('frame');
      if (frame !== null) hook.setFrame(Number(frame));
      else setPlaying(showUi);
    }
  }
  if (!showUi) $('drop-hint').hidden = true;
  render();
  hook.ready = true;
  requestAnimationFrame(tick);
})();
