// mrqp replay: the scene, the timeline, the side panel and window.mrqpReplay.
//
// World: Z up, metres, the scenarios' frame (the robot at the origin facing +x, the human in front of it).
// Every pose comes from the file's data (the writer's forward kinematics); this script places objects and
// interpolates between display frames (positions linearly, orientations by slerp).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { ColladaLoader } from 'three/examples/jsm/loaders/ColladaLoader.js';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';

const boot = window.__mrqpStarted;
const api = window.mrqpReplay;
const assets = window.mrqpAssets;
const meta = JSON.parse(document.getElementById('mrqp-meta').textContent);
const NOT_FINITE = -2147483648;

// Force arrows: metres per newton, feet and hands (the hands' forces are ten times smaller). Arrows are
// drawn over the bodies (no depth test), so that a sole's force shows through the leg it pushes up.
const FLOOR_M_PER_N = 0.001;
const HAND_M_PER_N = 0.005;
const COLORS = {
  robot: 0x1f77b4, human: 0xe8743b, force: 0xd62728, pole: 0x3a3a3a,
  skin: 0xd8b59a, ghost: 0x6fa8dc, collision: 0x17becf, runs: [0x000000, 0x2ca02c, 0x9467bd, 0x8c564b],
};
const $ = (id) => document.getElementById(id);

// ---------------------------------------------------------------------------------------------------------
// Data

async function decodeRun(run) {
  const bytes = await assets.bytes(run.data);
  const n = run.frames;
  const nch = run.scales.length;
  if (bytes.byteLength !== n * nch * 4) {
    throw new Error(`run ${run.label}: ${bytes.byteLength} data bytes for ${nch} channels of ${n} frames`);
  }
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const ch = [];
  for (let c = 0; c < nch; c++) {
    const out = new Float64Array(n);
    const s = run.scales[c];
    let acc = 0;
    for (let k = 0; k < n; k++) {
      acc = (acc + dv.getInt32((c * n + k) * 4, true)) | 0;
      out[k] = acc === NOT_FINITE ? NaN : acc * s;
    }
    ch.push(out);
  }
  return ch;
}

// The frame pair around t and the weight of the second (0 at a frame's own time).
function bracket(times, t) {
  const n = times.length;
  if (n === 0) return null;
  if (t <= times[0]) return [0, 0, 0];
  if (t >= times[n - 1]) return [n - 1, n - 1, 0];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid;
  }
  const a = (t - times[lo]) / (times[hi] - times[lo]);
  return a < 1e-9 ? [lo, lo, 0] : [lo, hi, a];
}

function lerp(ch, b) {
  const [i, j, a] = b;
  const x = ch[i], y = ch[j];
  if (a === 0 || !Number.isFinite(y)) return x;
  if (!Number.isFinite(x)) return y;
  return x + (y - x) * a;
}

// ---------------------------------------------------------------------------------------------------------
// Scene

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
const host = $('canvas-host');
// `?antialias=0` in the address makes the renderer without multisampling: a measurement of what MSAA costs
// (a WebGL context's antialiasing is fixed when it is made, so it is not one of the quality levels below).
const ANTIALIAS = new URLSearchParams(location.search).get('antialias') !== '0';
const renderer = new THREE.WebGLRenderer({ antialias: ANTIALIAS });
// The pixel ratio of full quality: the display's, at most 2 (a quality level multiplies it by its scale).
const BASE_PIXEL_RATIO = Math.min(window.devicePixelRatio || 1, 2);
renderer.setPixelRatio(BASE_PIXEL_RATIO);
renderer.shadowMap.enabled = true;
renderer.shadowMap.type = THREE.PCFShadowMap;
host.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xffffff);
const camera = new THREE.PerspectiveCamera(35, 1, 0.05, 60);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = false;

scene.add(new THREE.HemisphereLight(0xffffff, 0x9a9a9a, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 2.0);
sun.position.set(1.5, -2.5, 5.0);
sun.castShadow = true;
sun.shadow.mapSize.set(2048, 2048);
Object.assign(sun.shadow.camera, { left: -2.5, right: 2.5, top: 2.5, bottom: -2.5, near: 0.5, far: 12 });
sun.shadow.bias = -0.0005;
sun.shadow.radius = 3;
if ('intensity' in sun.shadow) sun.shadow.intensity = 0.55;
scene.add(sun);
scene.add(sun.target);

const floor = new THREE.Mesh(
  new THREE.PlaneGeometry(12, 12),
  new THREE.MeshStandardMaterial({ color: 0xf4f4f4, roughness: 0.95 }),
);
floor.receiveShadow = true;
floor.position.z = -0.002;
scene.add(floor);
// A floor grid in the x-y plane: 0.25 m cells, every metre darker.
function floorGrid(half, step) {
  const fine = [], major = [];
  for (let k = -half; k <= half + 1e-9; k += step) {
    const onMetre = Math.abs(k - Math.round(k)) < 1e-9;
    const into = onMetre ? major : fine;
    into.push(-half, k, 0, half, k, 0, k, -half, 0, k, half, 0);
  }
  const g = new THREE.Group();
  for (const [pts, color] of [[fine, 0xdedede], [major, 0xbdbdbd]]) {
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
    g.add(new THREE.LineSegments(geo, new THREE.LineBasicMaterial({ color })));
  }
  return g;
}
const grid = floorGrid(6, 0.25);
scene.add(grid);

// ---------------------------------------------------------------------------------------------------------
// Models

function parseXml(text, what) {
  const doc = new DOMParser().parseFromString(text, 'application/xml');
  const err = doc.querySelector('parsererror');
  if (err) throw new Error(`${what} is not valid XML: ${err.textContent.slice(0, 200)}`);
  return doc;
}
function numbers(s, n, dflt) {
  if (!s) return dflt;
  const v = s.trim().split(/\s+/).map(Number);
  return v.length === n && v.every(Number.isFinite) ? v : dflt;
}
function baseName(url) {
  return decodeURIComponent(String(url)).split(/[\\/]/).pop();
}
// A URDF mesh's path below its `meshes/` folder, the name of its inlined file (`mesh/<key>`): two files
// may share a base name (TALOS's torso/base_link.STL and gripper/base_link.STL). Same rule as the writer's
// `mesh_key` (src/assets.rs).
function meshKey(filename) {
  const f = String(filename);
  const i = f.indexOf('/meshes/');
  if (i >= 0) return f.slice(i + '/meshes/'.length);
  if (f.startsWith('meshes/')) return f.slice('meshes/'.length);
  return f.split('/').pop();
}

// The known warning of the COLLADA loader for Z-up files (undone below) is not repeated per mesh.
function quietCollada(fn) {
  const warn = console.warn;
  console.warn = (...a) => {
    if (typeof a[0] === 'string' && a[0].startsWith('THREE.ColladaLoader: You are loading an asset with a Z-UP')) return;
    warn.apply(console, a);
  };
  try { return fn(); } finally { console.warn = warn; }
}

// A URDF entity: per link, a group holding its visuals (meshes from the inlined COLLADA files).
async function urdfTemplate(model) {
  const doc = parseXml(await assets.text(model.urdf), `URDF of ${model.name}`);
  const materials = new Map();
  for (const m of doc.querySelectorAll('robot > material')) {
    const c = m.querySelector('color');
    if (c) materials.set(m.getAttribute('name'), numbers(c.getAttribute('rgba'), 4, null));
  }
  // Texture files as blob URLs, for the loader's URL modifier.
  const images = new Map();
  for (const name of assets.names()) {
    if (name.startsWith('mesh/') && /\.(jpe?g|png)$/i.test(name)) images.set(baseName(name), await assets.url(name));
  }
  // Textures load asynchronously: count them, to be ready only once all are in.
  const manager = new THREE.LoadingManager();
  manager.setURLModifier((url) => images.get(baseName(url)) || url);
  let pending = 0;
  const waiters = [];
  const [start, end, error] = [manager.itemStart, manager.itemEnd, manager.itemError];
  manager.itemStart = (url) => { pending++; start.call(manager, url); };
  manager.itemEnd = (url) => {
    pending--;
    end.call(manager, url);
    if (pending === 0) waiters.splice(0).forEach((f) => f());
  };
  manager.itemError = (url) => { console.error(`texture ${url} could not be loaded`); error.call(manager, url); };
  const loader = new ColladaLoader(manager);
  const stl = new STLLoader();
  const meshCache = new Map();
  // The drawn object of a mesh file: COLLADA scenes are cloned (their own materials); an STL geometry is
  // shared and drawn with the visual's URDF material (`plain`).
  async function mesh(file, plain) {
    const key = `mesh/${meshKey(file)}`;
    if (!assets.has(key)) throw new Error(`${model.name}: mesh ${file} is not in the file (as ${key})`);
    if (/\.stl$/i.test(key)) {
      if (!meshCache.has(key)) {
        const b = await assets.bytes(key);
        const geo = stl.parse(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
        if (!geo.getAttribute('normal')) geo.computeVertexNormals();
        meshCache.set(key, geo);
      }
      const m = new THREE.Mesh(meshCache.get(key), plain);
      m.userData.meshKey = key;
      return m;
    }
    if (!meshCache.has(key)) {
      const text = await assets.text(key);
      const scn = quietCollada(() => loader.parse(text, '')).scene;
      scn.rotation.set(0, 0, 0);
      scn.traverse((o) => {
        if (!o.isMesh) return;
        o.castShadow = true;
        o.receiveShadow = true;
        // The meshes' exporter wrote a fully transparent colour (<transparent> 1 1 1 0) that the files do not
        // mean: the robot is opaque.
        for (const m of Array.isArray(o.material) ? o.material : [o.material]) {
          m.transparent = false;
          m.opacity = 1;
        }
      });
      meshCache.set(key, scn);
    }
    const c = meshCache.get(key).clone(true);
    c.userData.meshKey = key;
    return c;
  }
  const wanted = new Set(model.links);
  const links = new Map();
  for (const link of doc.querySelectorAll('robot > link')) {
    const name = link.getAttribute('name');
    if (!wanted.has(name)) continue;
    const g = new THREE.Group();
    g.name = name;
    for (const v of link.querySelectorAll(':scope > visual')) {
      const o = v.querySelector(':scope > origin');
      const xyz = numbers(o && o.getAttribute('xyz'), 3, [0, 0, 0]);
      const rpy = numbers(o && o.getAttribute('rpy'), 3, [0, 0, 0]);
      const holder = new THREE.Group();
      holder.position.set(...xyz);
      holder.quaternion.setFromEuler(new THREE.Euler(rpy[0], rpy[1], rpy[2], 'ZYX'));
      const geom = v.querySelector(':scope > geometry > *');
      const matEl = v.querySelector(':scope > material');
      let rgba = matEl ? numbers(matEl.querySelector('color') && matEl.querySelector('color').getAttribute('rgba'), 4, null) : null;
      if (!rgba && matEl) rgba = materials.get(matEl.getAttribute('name')) || null;
      const plain = new THREE.MeshStandardMaterial({ color: rgba ? new THREE.Color(rgba[0], rgba[1], rgba[2]) : 0xbbbbbb, roughness: 0.6 });
      let obj = null;
      if (!geom) continue;
      if (geom.tagName === 'mesh') {
        obj = await mesh(geom.getAttribute('filename'), plain);
        const s = numbers(geom.getAttribute('scale'), 3, null);
        if (s) obj.scale.set(...s);
      } else if (geom.tagName === 'box') {
        const s = numbers(geom.getAttribute('size'), 3, [0.1, 0.1, 0.1]);
        obj = new THREE.Mesh(new THREE.BoxGeometry(...s), plain);
      } else if (geom.tagName === 'cylinder') {
        const r = Number(geom.getAttribute('radius')), l = Number(geom.getAttribute('length'));
        obj = new THREE.Mesh(new THREE.CylinderGeometry(r, r, l, 24), plain);
        obj.rotation.x = Math.PI / 2;
      } else if (geom.tagName === 'sphere') {
        obj = new THREE.Mesh(new THREE.SphereGeometry(Number(geom.getAttribute('radius')), 24, 16), plain);
      }
      if (obj) {
        obj.traverse((x) => { if (x.isMesh) x.castShadow = true; });
        holder.add(obj);
        g.add(holder);
      }
    }
    links.set(name, g);
  }
  if (pending > 0) await new Promise((r) => waiters.push(r));
  return model.links.map((n) => links.get(n) || new THREE.Group());
}

const unitSphere = new THREE.SphereGeometry(1, 32, 20);
// The coarse copies of the shapes' geometries (the 'low' detail of the quality levels: a 12 × 8 sphere has 168
// triangles instead of 1 216), and the way back.
const COARSE = new Map([[unitSphere, new THREE.SphereGeometry(1, 12, 8)]]);
const FINE = new Map([[COARSE.get(unitSphere), unitSphere]]);
function shapesTemplate(model, material) {
  const links = new Map(model.links.map((n) => [n, new THREE.Group()]));
  for (const s of model.shapes || []) {
    const g = links.get(s.link);
    if (!g) continue;
    let m;
    if (s.kind === 'ellipsoid') {
      m = new THREE.Mesh(unitSphere, material);
      m.scale.set(...s.size);
    } else {
      const fine = new THREE.CylinderGeometry(s.size[0], s.size[0], s.size[1], 32);
      const coarse = new THREE.CylinderGeometry(s.size[0], s.size[0], s.size[1], 12);
      COARSE.set(fine, coarse);
      FINE.set(coarse, fine);
      m = new THREE.Mesh(fine, material);
    }
    m.position.set(...s.centre);
    m.quaternion.set(...s.rotation);
    m.castShadow = true;
    g.add(m);
  }
  return model.links.map((n) => links.get(n));
}

const materials = {
  skin: new THREE.MeshStandardMaterial({ color: COLORS.skin, roughness: 0.7 }),
  pole: new THREE.MeshStandardMaterial({ color: COLORS.pole, roughness: 0.35, metalness: 0.6 }),
  // Translucent copies lie on or next to opaque surfaces (the ghost on the reconstruction, a comparison run on
  // the main one): a depth offset away from the camera makes the coincident fragments always the opaque
  // surface's, instead of alternating between the two from pixel to pixel and frame to frame (z-fighting),
  // so that a copy shows where it departs from what it lies on.
  ghost: new THREE.MeshStandardMaterial({
    color: COLORS.ghost, transparent: true, opacity: 0.28, depthWrite: false,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 4,
  }),
  collision: new THREE.MeshStandardMaterial({
    color: COLORS.collision, transparent: true, opacity: 0.4, depthWrite: false, roughness: 0.9,
    polygonOffset: true, polygonOffsetFactor: -1, polygonOffsetUnits: -4,
  }),
  force: new THREE.MeshStandardMaterial({ color: COLORS.force, roughness: 0.5, depthTest: false, transparent: true, opacity: 0.92 }),
};
function tinted(color) {
  return new THREE.MeshStandardMaterial({
    color, transparent: true, opacity: 0.35, depthWrite: false, roughness: 0.8,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 4,
  });
}
function arrowTint(color) {
  return new THREE.MeshStandardMaterial({ color, transparent: true, opacity: 0.6, depthTest: false, roughness: 0.8 });
}

// ---------------------------------------------------------------------------------------------------------
// Arrows, polygons, CoM markers

const shaftGeo = new THREE.CylinderGeometry(1, 1, 1, 12).translate(0, 0.5, 0);
const headGeo = new THREE.ConeGeometry(1, 1, 16).translate(0, -0.5, 0);
const Y = new THREE.Vector3(0, 1, 0);
class Arrow {
  constructor(material) {
    this.group = new THREE.Group();
    this.shaft = new THREE.Mesh(shaftGeo, material);
    this.head = new THREE.Mesh(headGeo, material);
    this.shaft.renderOrder = this.head.renderOrder = 10;
    this.group.add(this.shaft, this.head);
    this.length = 0;
    this.dir = new THREE.Vector3(0, 0, 1);
  }
  set(start, vec) {
    const len = vec.length();
    this.length = len;
    if (!(len > 0.004) || !Number.isFinite(start.x)) { this.group.visible = false; return; }
    this.group.visible = true;
    this.dir.copy(vec).divideScalar(len);
    this.group.position.copy(start);
    this.group.quaternion.setFromUnitVectors(Y, this.dir);
    const head = Math.min(0.05, 0.35 * len), r = 0.008;
    this.shaft.scale.set(r, len - head, r);
    this.head.scale.set(2.4 * r, head, 2.4 * r);
    this.head.position.set(0, len, 0);
  }
}

function polygon(points, color) {
  const g = new THREE.Group();
  if (!points || points.length < 3) return g;
  const shape = new THREE.Shape(points.map(([x, y]) => new THREE.Vector2(x, y)));
  const fill = new THREE.Mesh(new THREE.ShapeGeometry(shape),
    new THREE.MeshBasicMaterial({ color, transparent: true, opacity: 0.16, depthWrite: false }));
  fill.position.z = 0.001;
  const line = new THREE.LineLoop(
    new THREE.BufferGeometry().setFromPoints(points.map(([x, y]) => new THREE.Vector3(x, y, 0.002))),
    new THREE.LineBasicMaterial({ color }));
  g.add(fill, line);
  return g;
}

class ComMarker {
  constructor(color) {
    this.group = new THREE.Group();
    const mat = new THREE.MeshBasicMaterial({ color });
    this.ball = new THREE.Mesh(new THREE.SphereGeometry(0.022, 16, 12), mat);
    this.dot = new THREE.Mesh(new THREE.CircleGeometry(0.025, 24), mat);
    this.ring = new THREE.Mesh(new THREE.RingGeometry(0.035, 0.045, 32), mat);
    this.line = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]),
      new THREE.LineDashedMaterial({ color, dashSize: 0.03, gapSize: 0.02 }));
    this.group.add(this.ball, this.dot, this.ring, this.line);
    this.pos = new THREE.Vector3();
  }
  set(p) {
    this.group.visible = Number.isFinite(p.x);
    if (!this.group.visible) return;
    this.pos.copy(p);
    this.ball.position.copy(p);
    this.dot.position.set(p.x, p.y, 0.003);
    this.ring.position.set(p.x, p.y, 0.003);
    const a = this.line.geometry.attributes.position;
    a.setXYZ(0, p.x, p.y, p.z); a.setXYZ(1, p.x, p.y, 0.003); a.needsUpdate = true;
    this.line.computeLineDistances();
  }
}

// ---------------------------------------------------------------------------------------------------------
// Runs in the scene

const entityColor = (name) => (name === (meta.models[0] && meta.models[0].name) ? COLORS.robot : COLORS.human);
const runs = [];
const tmpV = new THREE.Vector3(), tmpV2 = new THREE.Vector3(), tmpQ = new THREE.Quaternion(), tmpQ2 = new THREE.Quaternion();

// A collision shape's mesh as a child of its link's group, placed by the page's `link_from_mesh` (the
// capsule along its y axis, as three.js makes it); hidden until the layer is switched on.
function addCollision(model, groups) {
  const out = [];
  for (const c of (model && model.collision) || []) {
    const l = model.links.indexOf(c.link);
    if (l < 0 || !groups[l]) continue;
    let geom;
    if (c.kind === 'sphere') geom = new THREE.SphereGeometry(c.radius, 24, 16);
    else if (c.kind === 'capsule') geom = new THREE.CapsuleGeometry(c.radius, c.length, 8, 24);
    else geom = new THREE.BoxGeometry(...c.size);
    const mesh = new THREE.Mesh(geom, materials.collision);
    const p = c.link_from_mesh;
    mesh.position.set(p[0], p[1], p[2]);
    mesh.quaternion.set(p[3], p[4], p[5], p[6]);
    mesh.name = `collision: ${c.name}`;
    mesh.renderOrder = 1;
    mesh.visible = layers.collision;
    groups[l].add(mesh);
    out.push({ meta: c, mesh });
  }
  return out;
}

async function buildRuns(templates) {
  for (let i = 0; i < meta.runs.length; i++) {
    const r = meta.runs[i];
    const ch = await decodeRun(r);
    const root = new THREE.Group();
    root.name = `run ${i}: ${r.label}`;
    const main = i === 0;
    const tint = main ? null : tinted(COLORS.runs[i % COLORS.runs.length]);
    const entities = r.entities.map((e) => {
      const tpl = templates.get(e.model);
      const groups = tpl.map((g) => {
        const c = g.clone(true);
        if (e.ghost || tint) {
          const m = e.ghost ? materials.ghost : tint;
          // Drawn after the opaque scene (renderOrder 1), so that what lies behind a translucent copy is there.
          c.traverse((o) => { if (o.isMesh) { o.material = m; o.castShadow = false; o.renderOrder = 1; } });
        }
        root.add(c);
        return c;
      });
      // The controller's collision geometries, on the main run's entities only (the "collision geometry" layer).
      const collision = main && !e.ghost ? addCollision(meta.models.find((m) => m.name === e.model), groups) : [];
      let com = null;
      if (e.com !== null && e.com !== undefined && !e.ghost) {
        com = new ComMarker(entityColor(e.model));
        root.add(com.group);
      }
      return { meta: e, groups, com, collision };
    });
    const arrows = r.arrows.map((a) => {
      const arrow = new Arrow(main ? materials.force : arrowTint(COLORS.runs[i % COLORS.runs.length]));
      root.add(arrow.group);
      return { meta: a, arrow };
    });
    const supports = new THREE.Group();
    for (const s of r.supports) supports.add(polygon(s.points, entityColor(s.entity)));
    root.add(supports);
    root.visible = main;
    scene.add(root);
    runs.push({ meta: r, index: i, ch, times: ch[r.time], root, entities, arrows, supports, visible: main });
  }
}

const layers = { forces: true, supports: true, com: true, ghost: true, collision: false };

function placeRun(run, t) {
  const b = bracket(run.times, t);
  if (!b) { run.root.visible = false; return; }
  const ch = run.ch;
  for (const e of run.entities) {
    const shown = !e.meta.ghost || layers.ghost;
    for (let l = 0; l < e.groups.length; l++) {
      const c = e.meta.ch + 7 * l;
      const g = e.groups[l];
      const [i, j, a] = b;
      const x = ch[c][i], xj = ch[c][j];
      const okI = Number.isFinite(x), okJ = Number.isFinite(xj);
      g.visible = shown && (okI || okJ);
      if (!g.visible) continue;
      const k = okI ? i : j, k2 = okJ ? j : i;
      tmpV.set(ch[c][k], ch[c + 1][k], ch[c + 2][k]);
      tmpQ.set(ch[c + 3][k], ch[c + 4][k], ch[c + 5][k], ch[c + 6][k]).normalize();
      if (a > 0 && k !== k2) {
        tmpV2.set(ch[c][k2], ch[c + 1][k2], ch[c + 2][k2]);
        tmpQ2.set(ch[c + 3][k2], ch[c + 4][k2], ch[c + 5][k2], ch[c + 6][k2]).normalize();
        tmpV.lerp(tmpV2, a);
        tmpQ.slerp(tmpQ2, a);
      }
      g.position.copy(tmpV);
      g.quaternion.copy(tmpQ);
    }
    if (e.com) {
      const c = e.meta.com;
      tmpV.set(lerp(ch[c], b), lerp(ch[c + 1], b), lerp(ch[c + 2], b));
      e.com.set(tmpV);
      e.com.group.visible = e.com.group.visible && layers.com;
    }
  }
  for (const { meta: m, arrow } of run.arrows) {
    const c = m.ch;
    const k = m.floor ? FLOOR_M_PER_N : HAND_M_PER_N;
    tmpV.set(lerp(ch[c], b), lerp(ch[c + 1], b), lerp(ch[c + 2], b));
    tmpV2.set(lerp(ch[c + 3], b) * k, lerp(ch[c + 4], b) * k, lerp(ch[c + 5], b) * k);
    arrow.set(tmpV, tmpV2);
    arrow.group.visible = arrow.group.visible && layers.forces;
  }
  run.supports.visible = layers.supports;
}

// ---------------------------------------------------------------------------------------------------------
// Time, camera, panel

const state = { t: 0, playing: false, speed: 1, view: 'paper', dirty: true, lastWall: null, loop: false };
let t0 = 0, t1 = 0;
let mainRun = null;

function phaseAt(run, t) {
  const r = run.meta;
  if (r.grasp === null || r.grasp === undefined) return '';
  const b = bracket(run.times, t);
  if (!b) return '';
  const g = run.ch[r.grasp][b[0]];
  if (!(g > 0.5)) return 'reach';
  if (r.grasp_time !== null && t - r.grasp_time < 0.25) return 'grasp';
  return 'motion';
}
function statusAt(run, t) {
  const b = bracket(run.times, t);
  if (!b || !run.meta.status.length) return '';
  return run.meta.status_names[run.meta.status[b[0]]] || '';
}

function sceneCentre() {
  const c = new THREE.Vector3(0.4, 0, 0.8);
  if (!mainRun) return c;
  const pts = [];
  for (const e of mainRun.entities) {
    if (e.meta.ghost || !e.groups.length) continue;
    const ch = mainRun.ch, k = e.meta.ch;
    if (Number.isFinite(ch[k][0])) pts.push([ch[k][0], ch[k + 1][0]]);
  }
  if (pts.length) {
    c.x = pts.reduce((s, p) => s + p[0], 0) / pts.length;
    c.y = pts.reduce((s, p) => s + p[1], 0) / pts.length;
  }
  return c;
}

const VIEWS = {
  // The paper's view (Fig. 5): from the robot's left side, a little in front and above.
  paper: (c) => [c.x + 0.9, c.y - 3.2, c.z + 0.55],
  front: (c) => [c.x + 3.4, c.y - 0.35, c.z + 0.35],
  side: (c) => [c.x, c.y - 3.4, c.z + 0.2],
  top: (c) => [c.x + 0.001, c.y - 0.002, c.z + 4.2],
};
function setView(name) {
  const f = VIEWS[name];
  if (!f) throw new Error(`unknown view ${name}; one of ${Object.keys(VIEWS).join(', ')}`);
  const c = sceneCentre();
  c.z = name === 'top' ? 0.4 : c.z;
  camera.position.set(...f(c));
  controls.target.copy(c);
  controls.update();
  state.view = name;
  for (const b of document.querySelectorAll('#views button')) b.classList.toggle('on', b.dataset.view === name);
  state.dirty = true;
}

function resize() {
  const w = Math.max(1, host.clientWidth), h = Math.max(1, host.clientHeight);
  renderer.setSize(w, h, false);
  renderer.domElement.style.width = '100%';
  renderer.domElement.style.height = '100%';
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  state.dirty = true;
}

const fmt = (x, d = 3) => (Number.isFinite(x) ? x.toFixed(d) : '–');

// Series plots: one canvas per series, the main run and the visible comparisons, a cursor.
const plots = [];
function buildPanel() {
  const runsBox = $('runs');
  for (const run of runs) {
    const lab = document.createElement('label');
    const cb = document.createElement('input');
    cb.type = 'checkbox';
    cb.checked = run.visible;
    cb.addEventListener('change', () => setRunVisible(run.index, cb.checked));
    run.checkbox = cb;
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = '#' + COLORS.runs[run.index % COLORS.runs.length].toString(16).padStart(6, '0');
    const r = run.meta;
    const extra = r.stopped ? ' (stopped early)' : '';
    lab.append(cb, sw, document.createTextNode(` ${r.label}${extra}`));
    lab.title = `${r.log}: ${r.ticks} ticks, ${r.frames} frames` + (r.stopped ? `\n${r.stopped}` : '');
    runsBox.appendChild(lab);
  }
  const layersBox = $('layers');
  const names = { forces: 'contact forces', supports: 'support polygons', com: 'CoM and its ground projection', ghost: 'mocap reference (ghost)', collision: 'collision geometry (controller)' };
  for (const k of Object.keys(layers)) {
    if (k === 'ghost' && !runs.some((r) => r.entities.some((e) => e.meta.ghost))) continue;
    if (k === 'collision' && !runs.some((r) => r.entities.some((e) => e.collision.length))) continue;
    const lab = document.createElement('label');
    const cb = document.createElement('input');
    cb.type = 'checkbox';
    cb.checked = layers[k];
    cb.addEventListener('change', () => { setLayer(k, cb.checked); });
    layerBoxes[k] = cb;
    lab.append(cb, document.createTextNode(' ' + names[k]));
    layersBox.appendChild(lab);
  }
  const box = $('series');
  if (mainRun) {
    for (const s of mainRun.meta.series) {
      const div = document.createElement('div');
      div.className = 'plot';
      const head = document.createElement('div');
      head.className = 'plot-head';
      const name = document.createElement('span');
      name.textContent = `${s.label} (${s.unit})`;
      const val = document.createElement('span');
      val.className = 'value';
      head.append(name, val);
      const cv = document.createElement('canvas');
      cv.height = 64;
      div.append(head, cv);
      box.appendChild(div);
      const p = { key: s.key, cv, val, unit: s.unit };
      cv.addEventListener('pointerdown', (ev) => {
        const rect = cv.getBoundingClientRect();
        seekNow(t0 + ((ev.clientX - rect.left) / rect.width) * (t1 - t0));
        pause();
      });
      plots.push(p);
    }
  }
  const ws = [...meta.warnings];
  if (ws.length) {
    $('warnings-box').hidden = false;
    for (const w of ws) {
      const li = document.createElement('li');
      li.textContent = w;
      $('warnings').appendChild(li);
    }
  }
  const sm = $('summary');
  const s = meta.summary;
  if (s) {
    const rows = [
      ['duration', s.duration_s, 's', 2], ['control rate', s.control_rate_hz, 'Hz', 0],
      ['QP failures', s.qp_failures, '', 0],
      ['human hand error, max', s.human_tracking_error_m && s.human_tracking_error_m.hands_max, 'm', 3],
      ['human CoM error, max', s.human_tracking_error_m && s.human_tracking_error_m.com_max, 'm', 3],
      ['robot pull force, max', s.robot_pull_force_n && s.robot_pull_force_n.max, 'N', 1],
      ['robot CoM backward shift', s.robot_com_backward_shift_m, 'm', 3],
      ['robot CoM margin, min', s.robot_com_margin_m && s.robot_com_margin_m.min, 'm', 3],
      ['human CoM margin, min', s.human_com_margin_m && s.human_com_margin_m.min, 'm', 3],
      ['QP step time, median', s.step_time_us && s.step_time_us.median, 'µs', 0],
    ];
    const table = document.createElement('table');
    for (const [k, v, u, d] of rows) {
      if (v === undefined || v === null) continue;
      const tr = document.createElement('tr');
      tr.innerHTML = '<td></td><td class="num"></td>';
      tr.children[0].textContent = k;
      tr.children[1].textContent = `${typeof v === 'number' ? fmt(v, d) : v} ${u}`;
      table.appendChild(tr);
    }
    const all = document.createElement('details');
    const pre = document.createElement('pre');
    pre.textContent = JSON.stringify(s, null, 1);
    all.append(Object.assign(document.createElement('summary'), { textContent: 'summary.json' }), pre);
    sm.append(table, all);
  } else {
    sm.textContent = 'no summary';
  }
  $('subtitle').textContent = meta.subtitle || '';
  $('about-text').textContent = `${meta.generator}; ${meta.library.package} ${meta.library.version} ` +
    `(${meta.library.licence}); ${runs.length} run(s), ${meta.rate_hz} display frames per second.`;
  drawLegend();
}

function drawLegend() {
  const hex = (c) => '#' + c.toString(16).padStart(6, '0');
  $('legend').innerHTML = '';
  const items = [
    [hex(COLORS.force), `contact forces: ${FLOOR_M_PER_N * 1000} mm/N at the feet, ${HAND_M_PER_N * 1000} mm/N at the hands`],
    [hex(COLORS.robot), 'robot: support polygon, CoM and its ground projection'],
    [hex(COLORS.human), 'human: support polygon, CoM and its ground projection'],
  ];
  if (runs.some((r) => r.entities.some((e) => e.meta.ghost))) items.push([hex(COLORS.ghost), 'human: mocap reference']);
  for (const [c, text] of items) {
    const d = document.createElement('div');
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = c;
    d.append(sw, document.createTextNode(' ' + text));
    $('legend').appendChild(d);
  }
}

// The plots' curves are drawn once into an off-screen canvas per plot (again when the visible runs or the
// width change); each frame copies it and draws the cursor.
let plotsKey = '';
function drawPlots() {
  const visible = runs.filter((r) => r.visible);
  const key = visible.map((r) => r.index).join(',') + '/' + plots.map((p) => p.cv.clientWidth).join(',');
  if (key !== plotsKey) {
    plotsKey = key;
    for (const p of plots) drawCurves(p, visible);
  }
  for (const p of plots) {
    const cv = p.cv, g = cv.getContext('2d');
    g.clearRect(0, 0, cv.width, cv.height);
    if (p.image) g.drawImage(p.image, 0, 0);
    if (!p.X) { p.val.textContent = '–'; continue; }
    g.strokeStyle = '#d62728'; g.lineWidth = 1.5;
    g.beginPath(); g.moveTo(p.X(state.t), 0); g.lineTo(p.X(state.t), cv.height); g.stroke();
    const s = mainRun.meta.series.find((x) => x.key === p.key);
    const b = bracket(mainRun.times, state.t);
    const v = s && b ? mainRun.ch[s.ch][b[0]] : NaN;
    p.val.textContent = `${fmt(v, Math.abs(v) >= 100 ? 0 : 3)} ${p.unit}`;
  }
}

function drawCurves(p, visible) {
  const cv = p.cv;
  const w = cv.clientWidth || 300;
  if (cv.width !== w) cv.width = w;
  const h = cv.height;
  const img = document.createElement('canvas');
  img.width = w; img.height = h;
  const g = img.getContext('2d');
  p.image = img;
  p.X = null;
  let lo = Infinity, hi = -Infinity;
  const lines = [];
  for (const run of visible) {
    const s = run.meta.series.find((x) => x.key === p.key);
    if (!s) continue;
    const v = run.ch[s.ch];
    for (const x of v) if (Number.isFinite(x)) { lo = Math.min(lo, x); hi = Math.max(hi, x); }
    lines.push([run, v]);
  }
  if (!(hi >= lo)) return;
  if (lo > 0 && lo < 0.3 * hi) lo = 0;
  if (hi - lo < 1e-12) { hi += 1; lo -= 1; }
  const pad = 0.08 * (hi - lo);
  lo -= pad; hi += pad;
  const X = (t) => ((t - t0) / Math.max(1e-9, t1 - t0)) * w;
  const Yv = (x) => h - ((x - lo) / (hi - lo)) * h;
  p.X = X;
  if (lo < 0 && hi > 0) {
    g.strokeStyle = '#cccccc'; g.lineWidth = 1;
    g.beginPath(); g.moveTo(0, Yv(0)); g.lineTo(w, Yv(0)); g.stroke();
  }
  if (mainRun && mainRun.meta.grasp_time !== null) {
    g.strokeStyle = '#999999'; g.setLineDash([3, 3]);
    g.beginPath(); g.moveTo(X(mainRun.meta.grasp_time), 0); g.lineTo(X(mainRun.meta.grasp_time), h); g.stroke();
    g.setLineDash([]);
  }
  for (const [run, v] of lines) {
    g.strokeStyle = '#' + COLORS.runs[run.index % COLORS.runs.length].toString(16).padStart(6, '0');
    g.lineWidth = run.index === 0 ? 1.4 : 1;
    g.beginPath();
    let pen = false;
    for (let k = 0; k < v.length; k++) {
      if (!Number.isFinite(v[k])) { pen = false; continue; }
      const x = X(run.times[k]), y = Yv(v[k]);
      if (pen) g.lineTo(x, y); else g.moveTo(x, y);
      pen = true;
    }
    g.stroke();
  }
}

function updateHud() {
  $('clock').textContent = `${state.t.toFixed(2)} s / ${t1.toFixed(2)} s`;
  const scrub = $('scrub');
  if (document.activeElement !== scrub) scrub.value = String(Math.round(((state.t - t0) / Math.max(1e-9, t1 - t0)) * 1000));
  const ph = mainRun ? phaseAt(mainRun, state.t) : '';
  $('phase').textContent = `phase: ${ph || '–'}`;
  const st = mainRun ? statusAt(mainRun, state.t) : '';
  const qp = $('qp');
  qp.textContent = `QP: ${st || '–'}`;
  qp.className = st === '' ? '' : (st === 'Solved' || st === 'AlmostSolved' ? 'ok' : 'bad');
  $('play').innerHTML = state.playing ? '&#10074;&#10074;' : '&#9654;';
}

function placeAll() {
  for (const run of runs) {
    run.root.visible = run.visible;
    if (run.visible) placeRun(run, state.t);
  }
}

// ---------------------------------------------------------------------------------------------------------
// Quality

// The levels the page draws at, best first. `scale` multiplies the full pixel ratio: the canvas keeps its CSS
// size and is drawn with scale² of its pixels, then stretched; `shadow` is the side (texels) of the sun's
// shadow map, 0 for no shadows; `detail` 'low' draws the human's and the pole's shapes from coarse
// geometries (a sixth of the triangles). 'full' is level 0, 'fast' the last level. Resolution goes first
// (what a GPU's frame costs most), then the shadows (a second pass over the scene), then the triangles (what a
// software renderer's frame costs most: ADR 0015's table).
const LEVELS = [
  { scale: 1, shadow: 2048, detail: 'high' },
  { scale: 0.75, shadow: 2048, detail: 'high' },
  { scale: 0.5, shadow: 2048, detail: 'high' },
  { scale: 0.5, shadow: 1024, detail: 'high' },
  { scale: 0.5, shadow: 0, detail: 'high' },
  { scale: 0.5, shadow: 0, detail: 'low' },
  { scale: 0.35, shadow: 0, detail: 'low' },
];
// 'auto': over windows of at least 1 s (and 2 frames) of frames drawn one after the other, the mean interval
// between frames is compared with the display's period (the shortest interval between two animation frames
// seen, at least 4 ms): above 1.2 periods the level steps down (two levels above 3 periods); at most 1.1
// periods for `upWait` ms, it steps up one level. A level stepped up to and found slow within 3 s waits twice
// as long (at most 60 s) before it is tried again.
const AUTO = { window_ms: 1000, slow: 1.2, fast: 1.1, jump: 3, up_wait_ms: 2000, up_wait_max_ms: 60000, retry_ms: 3000 };
const quality = {
  mode: 'auto', level: 0, changes: 0, period: 1000 / 60, fps: NaN,
  prevNow: null, prevDrew: false, winStart: null, winFrames: 0, fastSince: null, skip: 0,
  upWait: LEVELS.map(() => AUTO.up_wait_ms), lastUp: { level: -1, at: -Infinity },
};

let detail = 'high';
function applyLevel({ scale, shadow, detail: d = 'high' }) {
  if (d !== detail) {
    const swap = d === 'low' ? COARSE : FINE;
    scene.traverse((o) => { if (o.isMesh && swap.has(o.geometry)) o.geometry = swap.get(o.geometry); });
    detail = d;
  }
  const pr = BASE_PIXEL_RATIO * scale;
  if (renderer.getPixelRatio() !== pr) renderer.setPixelRatio(pr);
  sun.castShadow = shadow > 0;
  if (shadow > 0 && sun.shadow.mapSize.x !== shadow) {
    sun.shadow.mapSize.set(shadow, shadow);
    // Made again at the new size by the next render.
    if (sun.shadow.map) { sun.shadow.map.dispose(); sun.shadow.map = null; }
  }
  state.dirty = true;
}
function setLevel(i) {
  const q = quality;
  const k = Math.max(0, Math.min(LEVELS.length - 1, i));
  if (k !== q.level) q.changes++;
  q.level = k;
  applyLevel(LEVELS[k]);
  // The two frames after a change (programs compiled again, a new shadow map) are not measured.
  q.winStart = null;
  q.skip = 2;
  q.fastSince = null;
  showQuality();
}
// 'auto', 'full' or 'fast'.
function setQuality(mode) {
  if (!['auto', 'full', 'fast'].includes(mode)) throw new Error(`unknown quality ${mode}; one of auto, full, fast`);
  quality.mode = mode;
  if (quality.select) quality.select.value = mode;
  quality.upWait = LEVELS.map(() => AUTO.up_wait_ms);
  quality.lastUp = { level: -1, at: -Infinity };
  setLevel(mode === 'fast' ? LEVELS.length - 1 : 0);
}
function levelText() {
  const L = LEVELS[quality.level];
  const res = L.scale === 1 ? 'full resolution' : `${Math.round(L.scale * 100)} % resolution`;
  return `${res}, ${L.shadow > 0 ? `shadows ${L.shadow}²` : 'no shadows'}${L.detail === 'low' ? ', coarse human' : ''}`;
}
function showQuality() {
  const st = $('quality-state');
  if (st) st.textContent = levelText() + (Number.isFinite(quality.fps) ? ` · ${quality.fps.toFixed(0)} frames/s` : '');
  const badge = $('quality-badge');
  if (badge) {
    badge.hidden = quality.level === 0;
    badge.textContent = `reduced quality: ${levelText()}`;
  }
}

// Called once per animation frame: `now` its time (ms), `drew` whether the page drew in it.
function qualityTick(now, drew) {
  const q = quality;
  if (q.prevNow !== null && now - q.prevNow >= 4) q.period = Math.min(q.period, now - q.prevNow);
  // A gap of over 5 s (a hidden tab, a debugger) is no frame time.
  const consecutive = drew && q.prevDrew && now - q.prevNow < 5000;
  q.prevNow = now;
  q.prevDrew = drew;
  if (q.skip > 0) { q.skip--; q.winStart = null; return; }
  if (!consecutive || q.winStart === null) {
    q.winStart = drew ? now : null;
    q.winFrames = 0;
    return;
  }
  q.winFrames++;
  const span = now - q.winStart;
  if (span < AUTO.window_ms || q.winFrames < 2) return;
  const mean = span / q.winFrames;
  q.fps = 1000 / mean;
  q.winStart = now;
  q.winFrames = 0;
  if (q.mode === 'auto') {
    if (mean > AUTO.slow * q.period) {
      q.fastSince = null;
      if (q.lastUp.level === q.level && now - q.lastUp.at < AUTO.retry_ms) {
        q.upWait[q.level] = Math.min(AUTO.up_wait_max_ms, 2 * q.upWait[q.level]);
      }
      if (q.level < LEVELS.length - 1) { setLevel(q.level + (mean > AUTO.jump * q.period ? 2 : 1)); return; }
    } else if (mean <= AUTO.fast * q.period) {
      if (q.fastSince === null) q.fastSince = now - span;
      if (q.level > 0 && now - q.fastSince >= q.upWait[q.level - 1]) {
        q.lastUp = { level: q.level - 1, at: now };
        setLevel(q.level - 1);
        return;
      }
    } else {
      q.fastSince = null;
    }
  }
  showQuality();
}

// Time spent per drawn frame (ms): placing the objects and the panel, and submitting the 3D render.
const timing = { frames: 0, update: 0, render: 0 };
// The frame-rate baselines of `measureFps`: 'full' (the page as shown), 'shadow-kept' (the shadow map not
// redrawn: the depth pass left out, the main pass drawn), 'empty' (the 3D scene hidden: the canvas
// cleared and presented, the script run) and 'no-webgl' (the script run, nothing drawn to the canvas).
let drawMode = 'full';
// Measurement only: parts of the scene left out ('robot': the URDF entities, 'human': the human and its
// ghost, 'rest': floor, grid, pole, arrows, supports, CoM markers), and a busy wait added to each frame (ms).
const hidden = new Set();
let frameDelayMs = 0;
function hideParts() {
  const rest = !hidden.has('rest');
  floor.visible = rest;
  grid.visible = rest;
  for (const run of runs) {
    for (const e of run.entities) {
      const look = (meta.models.find((m) => m.name === e.meta.model) || {}).look;
      const part = look === 'urdf' ? 'robot' : look === 'human' ? 'human' : 'rest';
      if (hidden.has(part)) for (const g of e.groups) g.visible = false;
      if (e.com && !rest) e.com.group.visible = false;
    }
    if (!rest) {
      for (const { arrow } of run.arrows) arrow.group.visible = false;
      run.supports.visible = false;
    }
  }
}
function render() {
  if (frameDelayMs > 0) { const end = performance.now() + frameDelayMs; while (performance.now() < end); }
  const a = performance.now();
  placeAll();
  if (hidden.size) hideParts();
  updateHud();
  drawPlots();
  const b = performance.now();
  if (drawMode !== 'no-webgl') {
    scene.visible = drawMode !== 'empty';
    renderer.shadowMap.autoUpdate = drawMode !== 'shadow-kept';
    renderer.render(scene, camera);
    scene.visible = true;
    renderer.shadowMap.autoUpdate = true;
  }
  const c = performance.now();
  timing.frames++;
  timing.update += b - a;
  timing.render += c - b;
  state.dirty = false;
}

// ---------------------------------------------------------------------------------------------------------
// Loop and controls

let frameCount = 0;
function loop(now) {
  requestAnimationFrame(loop);
  if (state.playing) {
    if (state.lastWall !== null) {
      state.t += ((now - state.lastWall) / 1000) * state.speed;
      if (state.t >= t1) {
        if (state.loop) state.t = t0 + ((state.t - t1) % Math.max(1e-9, t1 - t0));
        else { state.t = t1; state.playing = false; }
      }
    }
    state.lastWall = now;
    state.dirty = true;
  } else {
    state.lastWall = null;
  }
  const drew = state.dirty;
  if (drew) { render(); frameCount++; }
  qualityTick(now, drew);
}

function clampT(t) { return Math.min(t1, Math.max(t0, Number(t))); }
function seekNow(t) { state.t = clampT(t); state.dirty = true; }
function play() { if (state.t >= t1) state.t = t0; state.playing = true; state.dirty = true; }
function pause() { state.playing = false; state.dirty = true; }
function setRunVisible(i, on) {
  const r = runs[i];
  if (!r) throw new Error(`no run ${i}`);
  r.visible = Boolean(on);
  if (r.checkbox) r.checkbox.checked = r.visible;
  state.dirty = true;
}

function wireControls() {
  $('play').addEventListener('click', () => (state.playing ? pause() : play()));
  const scrub = $('scrub');
  scrub.addEventListener('input', () => { seekNow(t0 + (Number(scrub.value) / 1000) * (t1 - t0)); pause(); });
  $('speed').addEventListener('change', (e) => { state.speed = Number(e.target.value); });
  for (const b of document.querySelectorAll('#views button')) b.addEventListener('click', () => setView(b.dataset.view));
  controls.addEventListener('change', () => { state.dirty = true; });
  quality.select = $('quality');
  if (quality.select) quality.select.addEventListener('change', (e) => { setQuality(e.target.value); });
  showQuality();
  window.addEventListener('keydown', (e) => {
    if (e.target && (e.target.tagName === 'INPUT' || e.target.tagName === 'SELECT')) return;
    if (e.code === 'Space') { e.preventDefault(); state.playing ? pause() : play(); }
    if (e.code === 'ArrowRight') seekNow(state.t + 1 / meta.rate_hz);
    if (e.code === 'ArrowLeft') seekNow(state.t - 1 / meta.rate_hz);
  });
  new ResizeObserver(resize).observe(host);
}

// Options in the address's fragment: #t=2.5&view=side&runs=0,2&play=1&speed=0.5&quality=full
function readHash() {
  const h = new URLSearchParams(location.hash.slice(1));
  if (h.has('quality')) setQuality(h.get('quality'));
  if (h.has('view')) setView(h.get('view'));
  if (h.has('runs')) {
    const on = new Set(h.get('runs').split(',').map(Number));
    runs.forEach((r) => setRunVisible(r.index, on.has(r.index)));
  }
  if (h.has('t')) seekNow(Number(h.get('t')));
  if (h.has('speed')) state.speed = Number(h.get('speed'));
  if (h.get('play') === '1') play();
}

// ---------------------------------------------------------------------------------------------------------
// The interface for tests and scripts

const nextFrame = () => new Promise((r) => requestAnimationFrame(() => r()));
const layerBoxes = {};
function setLayer(k, on) {
  layers[k] = on;
  if (layerBoxes[k]) layerBoxes[k].checked = on;
  if (k === 'collision') for (const r of runs) for (const e of r.entities) for (const c of e.collision) c.mesh.visible = on;
  state.dirty = true;
}

function qualityState() {
  const L = LEVELS[quality.level];
  const cv = renderer.domElement;
  return {
    quality: quality.mode, level: quality.level, scale: renderer.getPixelRatio() / BASE_PIXEL_RATIO,
    shadow: sun.castShadow ? sun.shadow.mapSize.x : 0, detail, levels: LEVELS.length,
    level_scale: L.scale, level_shadow: L.shadow, level_detail: L.detail,
    pixel_ratio: renderer.getPixelRatio(), canvas: [cv.width, cv.height], css: [cv.clientWidth, cv.clientHeight],
    antialias: ANTIALIAS, period_ms: quality.period, measured_fps: quality.fps,
  };
}

function poseOf(obj) {
  obj.updateWorldMatrix(true, false);
  const p = new THREE.Vector3(), q = new THREE.Quaternion(), s = new THREE.Vector3();
  obj.matrixWorld.decompose(p, q, s);
  return [p.x, p.y, p.z, q.x, q.y, q.z, q.w];
}

Object.assign(api, {
  meta,
  get t0() { return t0; },
  get t1() { return t1; },
  // Times (s) of run i's display frames.
  frameTimes: (i = 0) => Array.from(runs[i] ? runs[i].times : []),
  // Shows time t (s) and resolves once it is drawn.
  seek: async (t) => { pause(); seekNow(t); render(); await nextFrame(); return state.t; },
  play: () => { play(); },
  pause: () => { pause(); },
  setSpeed: (x) => { state.speed = Number(x); },
  setView: (name) => { setView(name); render(); },
  setRunVisible: (i, on) => { setRunVisible(i, on); render(); },
  state: () => ({ t: state.t, playing: state.playing, speed: state.speed, view: state.view,
    phase: mainRun ? phaseAt(mainRun, state.t) : '', status: mainRun ? statusAt(mainRun, state.t) : '' }),
  // The world placement [x, y, z, qx, qy, qz, qw] of every drawn link, read from the scene graph.
  drawnPoses: () => runs.map((r) => ({
    label: r.meta.label, visible: r.visible,
    entities: Object.fromEntries(r.entities.map((e) => [e.meta.name, {
      ghost: e.meta.ghost,
      links: Object.fromEntries(e.groups.map((g, l) => [meta.models.find((m) => m.name === e.meta.model).links[l], g.visible ? poseOf(g) : null])),
      com: e.com && e.com.group.visible ? e.com.pos.toArray() : null,
    }])),
  })),
  setLayer: (k, on) => { setLayer(k, on); render(); },
  // The main run's collision meshes: entity, name, frame, kind and size, and the mesh's world placement
  // [x, y, z, qx, qy, qz, qw] (m) read from the scene graph (whether the layer is shown or not).
  drawnCollision: () => (runs[0] ? runs[0].entities.flatMap((e) => e.collision.map(({ meta: c, mesh }) => ({
    entity: e.meta.name, name: c.name, frame: c.frame, kind: c.kind, frame_from_mesh: c.frame_from_mesh,
    link: c.link, link_from_frame: c.link_from_frame,
    visible: mesh.visible, pose: poseOf(mesh),
  }))) : []),
  // Run i's drawn robot meshes, per URDF entity and link: each mesh's inlined file (`mesh/<key>`), its
  // vertex count and the box [min x, y, z, max x, y, z] (m) of its vertices in the link's frame, as drawn
  // (the visual's origin and scale applied), read from the scene graph.
  drawnMeshes: (i = 0) => {
    const r = runs[i];
    if (!r) return null;
    const inv = new THREE.Matrix4(), m = new THREE.Matrix4(), v = new THREE.Vector3();
    const out = {};
    for (const e of r.entities) {
      const model = meta.models.find((x) => x.name === e.meta.model);
      if (!model || model.look !== 'urdf') continue;
      const links = {};
      e.groups.forEach((g, l) => {
        g.updateMatrixWorld(true);
        inv.copy(g.matrixWorld).invert();
        const list = [];
        g.traverse((o) => {
          let key = null;
          for (let p = o; p && p !== g; p = p.parent) if (p.userData.meshKey) { key = p.userData.meshKey; break; }
          if (!o.isMesh || !key) return;
          m.multiplyMatrices(inv, o.matrixWorld);
          const pos = o.geometry.getAttribute('position');
          const box = [Infinity, Infinity, Infinity, -Infinity, -Infinity, -Infinity];
          for (let k = 0; k < pos.count; k++) {
            v.fromBufferAttribute(pos, k).applyMatrix4(m);
            box[0] = Math.min(box[0], v.x); box[1] = Math.min(box[1], v.y); box[2] = Math.min(box[2], v.z);
            box[3] = Math.max(box[3], v.x); box[4] = Math.max(box[4], v.y); box[5] = Math.max(box[5], v.z);
          }
          list.push({ key, vertices: pos.count, box });
        });
        links[model.links[l]] = list;
      });
      out[e.meta.name] = links;
    }
    return out;
  },
  // Every drawn arrow: start (m), the force it stands for (N, from its length and scale), visibility.
  drawnArrows: () => runs.map((r) => ({
    label: r.meta.label,
    arrows: Object.fromEntries(r.arrows.map(({ meta: m, arrow }) => {
      const k = m.floor ? FLOOR_M_PER_N : HAND_M_PER_N;
      const f = arrow.dir.clone().multiplyScalar(arrow.length / k);
      return [m.contact, { visible: arrow.group.visible, start: arrow.group.position.toArray(), force: f.toArray(), m_per_n: k }];
    })),
  })),
  // The drawing quality: mode ('auto', 'full', 'fast'), level (0: full; `levels` of them), its resolution
  // scale, shadow-map side (texels, 0: none) and shapes' detail ('high', 'low'), the renderer's pixel ratio,
  // the canvas's drawing buffer and CSS size (px), whether it multisamples, the display period seen (ms) and
  // the last measured rate (frames/s).
  quality: () => qualityState(),
  // Sets the quality mode ('auto', 'full', 'fast'), draws, and returns the state.
  setQuality: (mode) => { setQuality(mode); render(); return qualityState(); },
  // Plays for `seconds` of wall time (looping at the end): the frames drawn per second and the mean time (ms)
  // a frame spends in this script (placing objects, the panel) and in submitting the 3D render. `mode`: 'full'
  // (the page as shown), or a baseline of the same browser in the same run: 'shadow-kept' (the shadow map not
  // redrawn), 'empty' (the 3D scene hidden: the canvas only cleared and presented) or 'no-webgl' (nothing
  // drawn to the canvas); the script's work is the same in all. `opts`: `quality` ('full' unless given:
  // 'auto', 'fast'), `settle_s` (seconds played before the measurement, for 'auto' to settle), `scale`,
  // `shadow` and `detail` (a level of its own: resolution scale, shadow-map side in texels, 0 none, 'high' or
  // 'low'), `start_level` (auto's
  // first level), `hide` (parts left out: 'robot', 'human', 'rest'), `delay_ms` (a busy wait added to each
  // frame). The quality and its level are as before afterwards.
  measureFps: async (seconds = 2, mode = 'full', opts = {}) => {
    if (!['full', 'shadow-kept', 'empty', 'no-webgl'].includes(mode)) throw new Error(`measureFps: unknown mode ${mode}`);
    const parts = opts.hide || [];
    for (const p of parts) if (!['robot', 'human', 'rest'].includes(p)) throw new Error(`measureFps: unknown part ${p}`);
    const before = { mode: quality.mode, level: quality.level };
    const wasPlaying = state.playing;
    if (opts.scale !== undefined || opts.shadow !== undefined || opts.detail !== undefined) {
      setQuality('full');
      quality.mode = 'fixed';
      applyLevel({
        scale: opts.scale === undefined ? 1 : Number(opts.scale),
        shadow: opts.shadow === undefined ? 2048 : Number(opts.shadow),
        detail: opts.detail === 'low' ? 'low' : 'high',
      });
    } else {
      setQuality(opts.quality || 'full');
      if (opts.start_level !== undefined) setLevel(Number(opts.start_level));
    }
    drawMode = mode;
    for (const p of parts) hidden.add(p);
    frameDelayMs = Number(opts.delay_ms) || 0;
    state.loop = true;
    state.t = t0; play();
    if (opts.settle_s > 0) await new Promise((r) => setTimeout(r, opts.settle_s * 1000));
    const start = performance.now(), c0 = frameCount, changes0 = quality.changes;
    const t0s = { ...timing };
    await new Promise((r) => setTimeout(r, seconds * 1000));
    const n = Math.max(1, timing.frames - t0s.frames);
    const out = {
      fps: (frameCount - c0) / ((performance.now() - start) / 1000),
      update_ms: (timing.update - t0s.update) / n,
      render_ms: (timing.render - t0s.render) / n,
      triangles: renderer.info.render.triangles,
      draw_calls: renderer.info.render.calls,
      mode,
      hide: parts,
      delay_ms: frameDelayMs,
      // The quality drawn at the end of the measurement, and how often auto changed it during it.
      ...qualityState(),
      level_changes: quality.changes - changes0,
    };
    drawMode = 'full';
    hidden.clear();
    frameDelayMs = 0;
    state.loop = false;
    if (!wasPlaying) pause();
    quality.mode = before.mode;
    setLevel(before.level);
    if (quality.select) quality.select.value = quality.mode;
    render();
    return out;
  },
});

// ---------------------------------------------------------------------------------------------------------
// Start

async function main() {
  const templates = new Map();
  for (const m of meta.models) {
    if (m.look === 'urdf') templates.set(m.name, await urdfTemplate(m));
    else if (m.look === 'human') templates.set(m.name, shapesTemplate(m, materials.skin));
    else templates.set(m.name, shapesTemplate(m, materials.pole));
  }
  await buildRuns(templates);
  mainRun = runs.find((r) => r.times.length > 0) || null;
  if (mainRun) {
    t0 = mainRun.times[0];
    t1 = mainRun.times[mainRun.times.length - 1];
  } else {
    const m = $('message');
    m.hidden = false;
    m.textContent = 'No run of this file has a logged tick: nothing to replay. ' + meta.warnings.join(' ');
  }
  state.t = t0;
  wireControls();
  buildPanel();
  resize();
  setView('paper');
  readHash();
  render();
  requestAnimationFrame(loop);
  await nextFrame();
  boot.resolve(api);
}

main().catch((e) => boot.fail('replay', e));
