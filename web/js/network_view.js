// The 3D view of the network page (three.js): the cage, the welded quad mesh the server
// answers, the curves with their counts as labels, the picked curve and the curves the last
// change moved. Renders on demand (a camera move, new data), not in a loop.

import * as THREE from 'three';
import {OrbitControls} from '../vendor/three/OrbitControls.js';

const COLOURS = {
  background: 0xf6f8fb,
  face: 0xdfe8f5,
  cageFace: 0xe9ecf2,
  edge: 0x5b6b8c,
  curve: 0x1d2433,
  selected: 0x2556c4,
  changed: 0xe07b00,
  patch: 0xffd27a,
};
const PICK_PIXELS = 9;    // a click this close to a curve picks it
const CLICK_PIXELS = 4;   // a pointer that moved further orbited instead of clicking
const LABEL_LIMIT = 400;  // above this many curves only the picked and moved ones are labelled

/** Möller–Trumbore: the distance along the ray (origin o, unit direction d) to triangle abc, or Infinity. */
function rayTriangle(o, d, a, b, c) {
  const e1 = b.clone().sub(a), e2 = c.clone().sub(a);
  const p = d.clone().cross(e2);
  const det = e1.dot(p);
  if (Math.abs(det) < 1e-12) return Infinity;
  const inv = 1 / det;
  const t0 = o.clone().sub(a);
  const u = t0.dot(p) * inv;
  if (u < 0 || u > 1) return Infinity;
  const q = t0.cross(e1);
  const v = d.dot(q) * inv;
  if (v < 0 || u + v > 1) return Infinity;
  const t = e2.dot(q) * inv;
  return t > 0 ? t : Infinity;
}

function distanceToSegment(px, py, ax, ay, bx, by) {
  const dx = bx - ax, dy = by - ay;
  const len2 = dx * dx + dy * dy;
  const t = len2 > 0 ? Math.max(0, Math.min(1, ((px - ax) * dx + (py - ay) * dy) / len2)) : 0;
  return Math.hypot(px - (ax + t * dx), py - (ay + t * dy));
}

/** Triangles of polygons (fans) as a flat index list. */
function fanIndices(faces, pick = null) {
  const out = [];
  faces.forEach((f, i) => {
    if (pick && !pick.has(i)) return;
    for (let k = 1; k + 1 < f.length; ++k) out.push(f[0], f[k], f[k + 1]);
  });
  return out;
}

/** The unique edges of polygons as a flat index list (pairs). */
function edgeIndices(faces) {
  const seen = new Set();
  const out = [];
  for (const f of faces) {
    f.forEach((a, k) => {
      const b = f[(k + 1) % f.length];
      const key = a < b ? `${a},${b}` : `${b},${a}`;
      if (seen.has(key)) return;
      seen.add(key);
      out.push(a, b);
    });
  }
  return out;
}

function positions(vertices) {
  return new THREE.Float32BufferAttribute(vertices.flatMap((v) => [v[0], v[1], v[2] || 0]), 3);
}

export class NetworkView {
  /**
   * `frame`: the element holding the canvas and the label layer; `onPick(key | null)` is called
   * when a curve is clicked (in the picture or on its label).
   */
  constructor(frame, {onPick}) {
    this.frame = frame;
    this.onPick = onPick;
    this.renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(COLOURS.background);
    this.canvas = this.renderer.domElement;
    this.canvas.className = 'view-canvas';
    this.canvas.setAttribute('role', 'img');
    this.canvas.setAttribute('aria-label', 'the network in 3D: drag to orbit, wheel to zoom, click a curve to pick it');
    this.labels = document.createElement('div');
    this.labels.className = 'labels';
    frame.append(this.canvas, this.labels);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
    const sky = new THREE.HemisphereLight(0xffffff, 0x9aa6bd, 1.5);
    sky.position.set(0, 0, 1);  // z is up in the cages
    this.scene.add(sky);
    // A light that moves with the camera, from above its right shoulder: the side looked at is lit.
    this.light = new THREE.DirectionalLight(0xffffff, 1.6);
    this.light.position.set(0.4, 0.8, 1);
    this.light.target.position.set(0, 0, -1);
    this.camera.add(this.light, this.light.target);
    this.scene.add(this.camera);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.addEventListener('change', () => this.render());

    this.groups = {cage: new THREE.Group(), mesh: new THREE.Group(), curves: new THREE.Group(), marks: new THREE.Group()};
    for (const g of Object.values(this.groups)) this.scene.add(g);

    this.cage = null;        // {vertices, faces}
    this.curves = [];        // [{key, ends, patches, points: [Vector3...]}]
    this.counts = new Map(); // key -> {count, target}
    this.selected = null;
    this.changed = new Set();
    this.highlightPatch = -1;
    this.patchFaces = [];    // per patch: indices into the mesh's faces
    this.mesh = null;
    this.stats = {quads: 0, triangles: 0, edges: 0, vertices: 0};
    this.labelButtons = new Map();

    this.setupPicking();
    new ResizeObserver(() => this.resize()).observe(frame);
    this.resize();
  }

  resize() {
    const w = Math.max(1, this.frame.clientWidth), h = Math.max(1, this.frame.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  /** A new cage: its faces (shown until a mesh arrives) and its curves; the camera frames it. */
  setCage(cage, curves) {
    this.cage = cage;
    const v = cage.vertices.map((p) => new THREE.Vector3(p[0], p[1], p[2] || 0));
    this.curves = curves.map((c) => ({...c, points: [v[c.ends[0]], v[c.ends[1]]]}));
    this.cageTriangles = [];
    cage.faces.forEach((f, p) => {
      for (let k = 1; k + 1 < f.length; ++k) this.cageTriangles.push({patch: p, a: v[f[0]], b: v[f[k]], c: v[f[k + 1]]});
    });
    this.counts = new Map();
    this.selected = null;
    this.changed = new Set();
    this.highlightPatch = -1;
    this.patchFaces = [];
    this.setMesh(null);
    this.drawCurves();
    this.frameCamera();
    this.buildLabels();
    this.render();
  }

  frameCamera() {
    const box = new THREE.Box3().setFromPoints(this.cage.vertices.map((p) => new THREE.Vector3(p[0], p[1], p[2] || 0)));
    const centre = box.getCenter(new THREE.Vector3());
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-6);
    this.radius = radius;
    const dir = new THREE.Vector3(0.9, -1.3, 1.1).normalize();
    // A flat cage (all z equal) is looked at from above, as it was drawn.
    if (box.max.z - box.min.z < 1e-6 * radius) dir.set(0, -0.35, 1).normalize();
    let distance = radius / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2));
    this.camera.up.set(0, 0, 1);
    this.controls.target.copy(centre);
    // The bounding sphere leaves a flat or long cage small: move in until the cage's corners
    // fill about 85 % of the view (a few steps, as perspective is not linear in the distance).
    for (let k = 0; k < 4; ++k) {
      this.camera.position.copy(centre).addScaledVector(dir, distance);
      this.camera.near = distance / 100;
      this.camera.far = distance * 100;
      this.camera.lookAt(centre);
      this.camera.updateProjectionMatrix();
      this.camera.updateMatrixWorld();
      let extent = 0;
      for (const p of this.cage.vertices) {
        const v = new THREE.Vector3(p[0], p[1], p[2] || 0).project(this.camera);
        extent = Math.max(extent, Math.abs(v.x), Math.abs(v.y));
      }
      if (!(extent > 0)) break;
      distance *= extent / 0.85;
    }
    this.camera.position.copy(centre).addScaledVector(dir, distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 100;
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }

  /** The server's welded mesh {vertices, faces} (null: show the cage), and each patch's faces. */
  setMesh(mesh, patchFaces = []) {
    this.mesh = mesh;
    this.patchFaces = patchFaces;
    this.clear(this.groups.mesh);
    this.clear(this.groups.cage);
    if (!mesh) {
      this.stats = {quads: 0, triangles: 0, edges: 0, vertices: 0};
      if (this.cage) this.groups.cage.add(this.surface(this.cage, COLOURS.cageFace, 0.85));
    } else {
      this.groups.mesh.add(this.surface(mesh, COLOURS.face, 1));
      const edges = new THREE.BufferGeometry();
      edges.setAttribute('position', positions(mesh.vertices));
      const pairs = edgeIndices(mesh.faces);
      edges.setIndex(pairs);
      // Dense meshes get fainter edges, so the surface still reads as a surface.
      const faint = Math.min(1, Math.max(0.25, Math.sqrt(3000 / Math.max(1, mesh.faces.length))));
      this.groups.mesh.add(new THREE.LineSegments(edges, new THREE.LineBasicMaterial({color: COLOURS.edge, transparent: faint < 1, opacity: faint})));
      this.stats = {
        quads: mesh.faces.filter((f) => f.length === 4).length,
        triangles: mesh.faces.filter((f) => f.length === 3).length,
        edges: pairs.length / 2,
        vertices: mesh.vertices.length,
      };
    }
    this.drawPatchHighlight();
    this.frame.dataset.quads = String(this.stats.quads);
    this.frame.dataset.edges = String(this.stats.edges);
    this.frame.dataset.vertices = String(this.stats.vertices);
    this.render();
  }

  surface({vertices, faces}, colour, opacity) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', positions(vertices));
    g.setIndex(fanIndices(faces));
    g.computeVertexNormals();
    const material = new THREE.MeshStandardMaterial({
      color: colour, side: THREE.DoubleSide, roughness: 0.85, metalness: 0,
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
      transparent: opacity < 1, opacity,
    });
    return new THREE.Mesh(g, material);
  }

  clear(group) {
    for (const child of [...group.children]) {
      group.remove(child);
      child.geometry?.dispose();
      child.material?.dispose();
    }
  }

  drawCurves() {
    this.clear(this.groups.curves);
    if (!this.curves.length) return;
    const g = new THREE.BufferGeometry().setFromPoints(this.curves.flatMap((c) => c.points.slice(0, -1).flatMap((p, k) => [p, c.points[k + 1]])));
    this.groups.curves.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({color: COLOURS.curve})));
    this.drawMarks();
  }

  /** Tubes along the picked curve and the curves the last change moved. */
  drawMarks() {
    this.clear(this.groups.marks);
    const radius = (this.radius || 1) / 160;
    const tube = (curve, colour, scale) => {
      for (let k = 0; k + 1 < curve.points.length; ++k) {
        const a = curve.points[k], b = curve.points[k + 1];
        const length = a.distanceTo(b);
        if (length <= 0) continue;
        const g = new THREE.CylinderGeometry(radius * scale, radius * scale, length, 8, 1);
        const m = new THREE.Mesh(g, new THREE.MeshStandardMaterial({color: colour, roughness: 0.5}));
        m.position.copy(a).add(b).multiplyScalar(0.5);
        m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), b.clone().sub(a).normalize());
        this.groups.marks.add(m);
      }
    };
    for (const c of this.curves) if (this.changed.has(c.key) && c.key !== this.selected) tube(c, COLOURS.changed, 1);
    const picked = this.curves.find((c) => c.key === this.selected);
    if (picked) tube(picked, COLOURS.selected, 1.5);
  }

  drawPatchHighlight() {
    if (this.patchHighlight) {
      this.groups.mesh.remove(this.patchHighlight);
      this.patchHighlight.geometry.dispose();
      this.patchHighlight.material.dispose();
      this.patchHighlight = null;
    }
    const faces = this.patchFaces[this.highlightPatch];
    if (!this.mesh || !faces) return;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', positions(this.mesh.vertices));
    g.setIndex(fanIndices(this.mesh.faces, new Set(faces)));
    g.computeVertexNormals();
    this.patchHighlight = new THREE.Mesh(g, new THREE.MeshStandardMaterial({
      color: COLOURS.patch, side: THREE.DoubleSide, polygonOffset: true, polygonOffsetFactor: 0.5, polygonOffsetUnits: 0.5,
    }));
    this.groups.mesh.add(this.patchHighlight);
  }

  /** Counts per curve key ({count, target}), the picked curve and the moved ones. */
  setCounts(counts, {selected = this.selected, changed = new Set()} = {}) {
    this.counts = counts;
    this.selected = selected;
    this.changed = changed;
    this.drawMarks();
    this.updateLabelTexts();
    this.render();
  }

  select(key) {
    this.selected = key;
    this.drawMarks();
    this.updateLabelTexts();
    this.render();
  }

  showPatch(index) {
    this.highlightPatch = index;
    this.drawPatchHighlight();
    this.render();
  }

  buildLabels() {
    this.labelButtons = new Map();
    const buttons = this.curves.map((c) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.className = 'curve-label';
      b.dataset.curve = c.key;
      b.hidden = true;
      b.addEventListener('click', () => this.onPick(c.key));
      this.labelButtons.set(c.key, b);
      return b;
    });
    this.labels.replaceChildren(...buttons);
    this.updateLabelTexts();
  }

  updateLabelTexts() {
    for (const c of this.curves) {
      const b = this.labelButtons.get(c.key);
      if (!b) continue;
      const n = this.counts.get(c.key);
      b.textContent = n ? String(n.count) : '·';
      b.dataset.count = n ? String(n.count) : '';
      b.classList.toggle('selected', c.key === this.selected);
      b.classList.toggle('changed', this.changed.has(c.key));
      b.setAttribute('aria-pressed', String(c.key === this.selected));
      b.setAttribute('aria-label', n ? `curve ${c.ends[0]}–${c.ends[1]}: ${n.count} edges (target ${n.target.toFixed(2)})` :
        `curve ${c.ends[0]}–${c.ends[1]}`);
    }
  }

  /** Screen position (CSS pixels in the frame) of a world point, or null behind the camera. */
  project(p) {
    const v = p.clone().project(this.camera);
    if (v.z < -1 || v.z > 1) return null;
    return [(v.x + 1) / 2 * this.frame.clientWidth, (1 - v.y) / 2 * this.frame.clientHeight];
  }

  /** True when a cage face of another patch lies between the camera and point p. */
  occluded(p, patches) {
    const o = this.camera.position;
    const d = p.clone().sub(o);
    const dist = d.length();
    d.normalize();
    for (const t of this.cageTriangles) {
      if (patches.includes(t.patch)) continue;
      if (rayTriangle(o, d, t.a, t.b, t.c) < dist * (1 - 1e-4)) return true;
    }
    return false;
  }

  placeLabels() {
    const all = this.curves.length <= LABEL_LIMIT;
    for (const c of this.curves) {
      const b = this.labelButtons.get(c.key);
      if (!b) continue;
      const wanted = all || c.key === this.selected || this.changed.has(c.key);
      const mid = c.points[0].clone().lerp(c.points[c.points.length - 1], 0.5);
      const at = wanted ? this.project(mid) : null;
      const hidden = !at || at[0] < 0 || at[1] < 0 || at[0] > this.frame.clientWidth || at[1] > this.frame.clientHeight ||
        (c.key !== this.selected && this.occluded(mid, c.patches));
      b.hidden = hidden;
      if (!hidden) b.style.transform = `translate(${at[0].toFixed(1)}px, ${at[1].toFixed(1)}px) translate(-50%, -50%)`;
    }
  }

  render() {
    if (!this.renderer) return;
    this.renderer.render(this.scene, this.camera);
    this.placeLabels();
  }

  /** The curve drawn nearest to a point of the frame (CSS pixels), within PICK_PIXELS. */
  curveAt(x, y) {
    let best = null, bestDistance = PICK_PIXELS;
    for (const c of this.curves) {
      for (let k = 0; k + 1 < c.points.length; ++k) {
        const a = this.project(c.points[k]), b = this.project(c.points[k + 1]);
        if (!a || !b) continue;
        const d = distanceToSegment(x, y, a[0], a[1], b[0], b[1]);
        if (d < bestDistance) [best, bestDistance] = [c.key, d];
      }
    }
    return best;
  }

  /** The frame position (CSS pixels) of the point at `t` (0..1) along a straight curve. */
  curvePoint(key, t) {
    const c = this.curves.find((x) => x.key === key);
    return c ? this.project(c.points[0].clone().lerp(c.points[c.points.length - 1], t)) : null;
  }

  setupPicking() {
    let down = null;
    this.canvas.addEventListener('pointerdown', (e) => {
      down = [e.clientX, e.clientY];
    });
    this.canvas.addEventListener('pointerup', (e) => {
      if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > CLICK_PIXELS) return;
      down = null;
      const r = this.canvas.getBoundingClientRect();
      this.onPick(this.curveAt(e.clientX - r.left, e.clientY - r.top));
    });
  }

  /** Fraction of the canvas's pixels that differ from the background (what WebGL drew). */
  coverage() {
    const c = document.createElement('canvas');
    c.width = this.canvas.width;
    c.height = this.canvas.height;
    const g = c.getContext('2d', {willReadFrequently: true});
    g.drawImage(this.canvas, 0, 0);
    const data = g.getImageData(0, 0, c.width, c.height).data;
    const hex = COLOURS.background;  // the canvas holds it as written (sRGB), not as THREE.Color keeps it
    const [r, gr, b] = [(hex >> 16) & 255, (hex >> 8) & 255, hex & 255];
    let drawn = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (Math.abs(data[i] - r) + Math.abs(data[i + 1] - gr) + Math.abs(data[i + 2] - b) > 12) ++drawn;
    }
    return drawn / (data.length / 4);
  }
}
