// Two synchronised three.js views (input and result) of meshes of any size: one draw call per
// primitive, typed arrays only, rendered on demand (when the camera moves or a setting changes).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

// The Draco decoder is the one three.js ships, served beside DRACOLoader.js (its default path).
const draco = new DRACOLoader();
const gltfLoader = new GLTFLoader().setDRACOLoader(draco);

// The saliency attributes of the service's .drc results, by their Draco unique ids.
const RESULT_DRACO_IDS = { position: 0, _saliency: 1, _feature_class: 2, _principal_dir: 3 };
const RESULT_DRACO_TYPES = {
  position: 'Float32Array', _saliency: 'Float32Array', _feature_class: 'Uint8Array', _principal_dir: 'Float32Array',
};

// The feature classes of _FEATURE_CLASS (core/mesh/vertex_saliency.h), with their colours.
export const CLASSES = [
  { value: 0, name: 'surface', color: [0.72, 0.74, 0.77] },
  { value: 1, name: 'crease', color: [0.91, 0.35, 0.12] },
  { value: 2, name: 'corner', color: [0.10, 0.35, 0.85] },
  { value: 255, name: 'none', color: [0.15, 0.15, 0.15] },
];
const PLAIN = [0.72, 0.74, 0.77];

// OFF (which three.js has no loader for): vertices, then polygons, fanned into triangles.
function parseOff(text) {
  const words = text.replace(/#[^\n]*/g, ' ').split(/\s+/).filter(Boolean);
  let at = 0;
  if (/^[A-Z]*OFF$/.test(words[0])) at = 1;
  const vertices = Number(words[at]), faces = Number(words[at + 1]);
  if (!Number.isInteger(vertices) || !Number.isInteger(faces)) throw new Error('not an OFF file');
  at += 3;
  const positions = new Float32Array(vertices * 3);
  for (let i = 0; i < vertices * 3; ++i) positions[i] = Number(words[at++]);
  const index = [];
  for (let f = 0; f < faces; ++f) {
    const n = Number(words[at++]);
    const first = Number(words[at]);
    for (let k = 1; k + 1 < n; ++k) index.push(first, Number(words[at + k]), Number(words[at + k + 1]));
    at += n;
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setIndex(vertices > 65535 ? new THREE.Uint32BufferAttribute(index, 1) : new THREE.Uint16BufferAttribute(index, 1));
  return geometry;
}

// The meshes of a file as one three.js object; `result` says it is one of the service's outputs
// (a .drc then carries the saliency attributes under known ids).
export async function loadMeshFile(buffer, format, result = false) {
  if (format === 'glb' || format === 'gltf') {
    const gltf = await gltfLoader.parseAsync(buffer, '');
    return gltf.scene;
  }
  let geometry;
  if (format === 'drc') {
    geometry = await new Promise((resolve, reject) => {
      if (result) draco.decodeDracoFile(buffer, resolve, RESULT_DRACO_IDS, RESULT_DRACO_TYPES, THREE.LinearSRGBColorSpace, reject);
      else draco.parse(buffer, resolve, reject);
    });
  } else if (format === 'ply') {
    geometry = new PLYLoader().parse(buffer);
  } else if (format === 'obj') {
    return new OBJLoader().parse(new TextDecoder().decode(buffer));
  } else if (format === 'off') {
    geometry = parseOff(new TextDecoder().decode(buffer));
  } else {
    throw new Error(`no viewer for ${format}`);
  }
  return new THREE.Mesh(geometry);
}

// Writes the colour of t in [0, 1] (blue, through teal, to yellow) at out[at..at+2]: no
// allocation per vertex.
const RAMP = [[0.23, 0.30, 0.75], [0.13, 0.66, 0.60], [0.99, 0.91, 0.14]];
function ramp(t, out, at) {
  const s = Math.min(1, Math.max(0, t)) * 2;
  const [a, b] = s < 1 ? [RAMP[0], RAMP[1]] : [RAMP[1], RAMP[2]];
  const f = s < 1 ? s : s - 1;
  for (let k = 0; k < 3; ++k) out[at + k] = a[k] + (b[k] - a[k]) * f;
}

// Fills the geometry's colour attribute for `mode`; false when the mesh lacks what it needs.
function paint(geometry, mode) {
  const n = geometry.attributes.position.count;
  let color = geometry.getAttribute('color');
  if (!color || color.itemSize !== 3 || !(color.array instanceof Float32Array)) {
    color = new THREE.BufferAttribute(new Float32Array(n * 3), 3);
    geometry.setAttribute('color', color);
  }
  const out = color.array;
  const classes = geometry.getAttribute('_feature_class'), saliency = geometry.getAttribute('_saliency');
  if (mode === 'class' && classes) {
    const table = new Array(256).fill(PLAIN);
    for (const c of CLASSES) table[c.value] = c.color;
    for (let i = 0; i < n; ++i) out.set(table[classes.getX(i)], 3 * i);
  } else if (mode.startsWith('saliency') && saliency) {
    const k = Number(mode.slice(8));
    for (let i = 0; i < n; ++i) ramp(saliency.getComponent(i, k), out, 3 * i);
  } else {
    return false;
  }
  color.needsUpdate = true;
  return true;
}

// Vertices per feature class over every mesh of `object` (none without _FEATURE_CLASS).
export function classCounts(object) {
  const counts = Object.fromEntries(CLASSES.map((c) => [c.name, 0]));
  let any = false;
  object.traverse((o) => {
    const classes = o.isMesh && o.geometry.getAttribute('_feature_class');
    if (!classes) return;
    any = true;
    const perValue = new Float64Array(256);  // counted by byte value, then named
    for (let i = 0; i < classes.count; ++i) perValue[classes.getX(i)] += 1;
    for (let v = 0; v < 256; ++v) {
      if (perValue[v]) counts[CLASSES.find((c) => c.value === v)?.name ?? 'none'] += perValue[v];
    }
  });
  return any ? counts : null;
}

class View {
  constructor(canvas, camera) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xe9ecef);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667080, 1.6));
    this.light = new THREE.DirectionalLight(0xffffff, 1.4);  // follows the camera (render)
    this.scene.add(this.light, this.light.target);
    this.camera = camera;
    this.object = null;
  }
  show(object) {
    if (this.object) this.scene.remove(this.object);
    this.object = object;
    if (object) this.scene.add(object);
  }
  resize() {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    if (w && h && (this.canvas.width !== Math.round(w * this.renderer.getPixelRatio()))) this.renderer.setSize(w, h, false);
  }
  render(target) {
    this.resize();
    this.light.position.copy(this.camera.position);  // the side looked at is lit
    this.light.target.position.copy(target);
    this.renderer.render(this.scene, this.camera);
  }
}

// The two views: one camera, moved by either canvas, so that both always show the same side.
export class Viewer {
  constructor(inputCanvas, resultCanvas) {
    this.camera = new THREE.PerspectiveCamera(35, 4 / 3, 0.01, 1000);
    this.views = [new View(inputCanvas, this.camera), new View(resultCanvas, this.camera)];
    this.controls = this.views.map((v) => new OrbitControls(this.camera, v.canvas));
    this.controls[1].target = this.controls[0].target;  // one target for both
    this.controls.forEach((c) => c.addEventListener('change', () => this.requestRender()));
    this.settings = { color: 'class', shading: 'flat', wireframe: false };
    this.materials = [];
    new ResizeObserver(() => this.requestRender()).observe(resultCanvas);
    this.pending = false;
    this.frames = 0;
    this.lastFrameMs = 0;
  }
  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      const { clientWidth: w, clientHeight: h } = this.views[1].canvas;
      if (w && h) this.camera.aspect = w / h;
      this.camera.updateProjectionMatrix();
      const start = performance.now();
      this.views.forEach((v) => v.render(this.controls[0].target));
      this.frames += 1;
      this.lastFrameMs = performance.now() - start;
      document.body.dataset.frames = this.frames;  // for the page's benchmark (bench/page.mjs)
    });
  }
  // Shows `object` in view 0 (input) or 1 (result), with our materials on its meshes.
  set(which, object) {
    if (object) {
      object.traverse((o) => {
        if (!o.isMesh) return;
        if (!o.geometry.getAttribute('normal')) o.geometry.computeVertexNormals();
        o.material = new THREE.MeshLambertMaterial({ side: THREE.DoubleSide });
        o.userData.which = which;
      });
    }
    this.views[which].show(object);
    this.apply();
  }
  // Colour, shading and wireframe on every mesh (the input is plain: it has no saliency).
  apply(settings = {}) {
    Object.assign(this.settings, settings);
    for (const view of this.views) {
      view.object?.traverse((o) => {
        if (!o.isMesh) return;
        const coloured = o.userData.which === 1 && this.settings.color !== 'plain' && paint(o.geometry, this.settings.color);
        o.material.vertexColors = coloured;
        o.material.color.setRGB(...(coloured ? [1, 1, 1] : PLAIN));
        o.material.flatShading = this.settings.shading === 'flat';
        o.material.wireframe = this.settings.wireframe;
        o.material.needsUpdate = true;
      });
    }
    this.requestRender();
  }
  // Frames what is shown (the result's bounds, else the input's), looking from the front.
  resetView() {
    const object = this.views[1].object ?? this.views[0].object;
    if (!object) return;
    const box = new THREE.Box3().setFromObject(object);
    const sphere = box.getBoundingSphere(new THREE.Sphere());
    const r = sphere.radius || 1;
    this.controls[0].target.copy(sphere.center);
    this.camera.near = r / 100;
    this.camera.far = r * 100;
    this.camera.position.copy(sphere.center).add(new THREE.Vector3(0.6, 0.5, 1).normalize().multiplyScalar(r * 2.3));
    this.camera.lookAt(sphere.center);
    this.controls.forEach((c) => c.update());
    this.requestRender();
  }
  triangles(which) {
    let n = 0;
    this.views[which].object?.traverse((o) => {
      if (o.isMesh) n += (o.geometry.index ? o.geometry.index.count : o.geometry.attributes.position.count) / 3;
    });
    return n;
  }
}
