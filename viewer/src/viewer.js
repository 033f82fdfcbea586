// The planemap viewer: point clouds, planar regions, meshes and trajectories of a planemap.viewer/1
// scene (see include/planemap/viewer.hpp), drawn with three.js. Bundled by viewer/build.mjs into
// one script that the planemap CLI embeds in its page; nothing is fetched but the scene itself (and
// that only when served by `planemap view` without --html).

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

// Colours are the palette's sRGB bytes, shown as they are (the PNGs and PLYs use the same bytes).
THREE.ColorManagement.enabled = false;

const $ = (id) => document.getElementById(id);

function bytes(b64) {
  const text = atob(b64);
  const out = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) out[i] = text.charCodeAt(i);
  return out;
}
const f32 = (b64) => { const b = bytes(b64); return new Float32Array(b.buffer, 0, b.length / 4); };
const i32 = (b64) => { const b = bytes(b64); return new Int32Array(b.buffer, 0, b.length / 4); };
const u32 = (b64) => { const b = bytes(b64); return new Uint32Array(b.buffer, 0, b.length / 4); };

async function loadScene() {
  const text = $('planemap-scene').textContent.trim();
  if (text) return JSON.parse(text);
  const response = await fetch('scene.json');
  if (!response.ok) throw new Error(`scene.json: HTTP ${response.status}`);
  return response.json();
}

// Turbo-like colour map for heights: t in [0, 1] -> [r, g, b] bytes.
function heightColor(t) {
  const stops = [[48, 18, 59], [70, 134, 251], [27, 229, 181], [164, 252, 60], [251, 185, 56], [228, 70, 10], [122, 4, 3]];
  const x = Math.min(Math.max(t, 0), 1) * (stops.length - 1);
  const i = Math.min(Math.floor(x), stops.length - 2), f = x - i;
  return stops[i].map((a, k) => Math.round(a + (stops[i + 1][k] - a) * f));
}

// Region outlines and pieces are triangulated in the plane's own 2D frame.
function planeBasis(normal) {
  const n = new THREE.Vector3(...normal).normalize();
  const helper = Math.abs(n.z) < 0.9 ? new THREE.Vector3(0, 0, 1) : new THREE.Vector3(1, 0, 0);
  const u = new THREE.Vector3().crossVectors(helper, n).normalize();
  const v = new THREE.Vector3().crossVectors(n, u);
  return { n, u, v };
}
function ringPoints(flat) {
  const points = [];
  for (let i = 0; i + 2 < flat.length; i += 3) points.push(new THREE.Vector3(flat[i], flat[i + 1], flat[i + 2]));
  return points;
}

class Viewer {
  constructor(scene) {
    this.data = scene;
    this.palette = new Map();
    const ids = i32(scene.palette.ids), rgb = bytes(scene.palette.rgb);
    ids.forEach((id, k) => this.palette.set(id, [rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]]));
    this.none = scene.palette.none;
    this.regions = [];          // {key, doc, region, color, convex, boundary, fill, arrow, row}
    this.pickables = [];
    this.hovered = null;
    this.selected = null;
    this.clouds = [];

    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
    this.renderer.setPixelRatio(window.devicePixelRatio);
    this.renderer.setClearColor(0x1e2127);
    $('view').appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.01, 1e5);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestRender());
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.6));
    const sun = new THREE.DirectionalLight(0xffffff, 0.8);
    sun.position.set(0.4, -0.6, 1);
    this.scene.add(sun);

    this.bounds = new THREE.Box3();        // everything
    this.regionBounds = new THREE.Box3();  // the regions: what the camera looks at first
    this.buildClouds();
    this.buildRegions();
    this.buildMeshes();
    this.buildTrajectories();
    this.buildLegend();
    this.fitCamera();
    this.bindUi();
    this.resize();
    window.addEventListener('resize', () => this.resize());
    $('title').textContent = scene.title;
    const points = this.clouds.reduce((n, c) => n + c.count, 0);
    $('status').textContent = `${points.toLocaleString('en')} points · ${this.regions.length} regions · ` +
      `${scene.meshes.length} meshes · ${scene.trajectories.length} trajectories`;
  }

  color(id) { return id < 0 ? this.none : (this.palette.get(id) || this.none); }

  buildClouds() {
    this.pointsMaterial = new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true });
    for (const c of this.data.clouds) {
      const positions = f32(c.positions);
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
      geometry.setAttribute('color', new THREE.BufferAttribute(new Uint8Array(c.count * 3), 3, true));
      geometry.computeBoundingBox();
      geometry.computeBoundingSphere();
      const points = new THREE.Points(geometry, this.pointsMaterial);
      points.raycast = () => {};  // picking is on regions; a million points would be slow to raycast
      this.scene.add(points);
      if (c.count > 0) this.bounds.union(geometry.boundingBox);
      this.clouds.push({ name: c.name, count: c.count, positions, points,
        labels: c.labels ? i32(c.labels) : null, regions: c.regions ? i32(c.regions) : null });
    }
    const select = $('color-by');
    if (!this.clouds.some((c) => c.regions)) select.value = this.clouds.some((c) => c.labels) ? 'label' : 'height';
    this.colorPoints(select.value);
  }

  colorPoints(mode) {
    let zmin = Infinity, zmax = -Infinity;
    if (mode === 'height') {
      for (const c of this.clouds) for (let i = 2; i < c.positions.length; i += 3) {
        const z = c.positions[i]; if (z < zmin) zmin = z; if (z > zmax) zmax = z;
      }
    }
    const span = zmax > zmin ? zmax - zmin : 1;
    for (const c of this.clouds) {
      const attribute = c.points.geometry.getAttribute('color');
      const out = attribute.array;
      const ids = mode === 'region' ? c.regions : mode === 'label' ? c.labels : null;
      const cache = new Map();
      for (let i = 0; i < c.count; ++i) {
        let rgb;
        if (mode === 'height') {
          rgb = heightColor((c.positions[3 * i + 2] - zmin) / span);
        } else {
          const id = ids ? ids[i] : -1;
          rgb = cache.get(id);
          if (!rgb) { rgb = this.color(id); cache.set(id, rgb); }
        }
        out[3 * i] = rgb[0]; out[3 * i + 1] = rgb[1]; out[3 * i + 2] = rgb[2];
      }
      attribute.needsUpdate = true;
    }
    this.requestRender();
  }

  buildRegions() {
    const many = this.data.regions.length > 1;
    this.regionGroups = { convex: new THREE.Group(), boundary: new THREE.Group(), normals: new THREE.Group(), fill: new THREE.Group() };
    Object.values(this.regionGroups).forEach((g) => this.scene.add(g));
    this.regionGroups.normals.visible = false;
    this.data.regions.forEach((doc, d) => {
      for (const region of doc.regions) {
        const key = `${d}:${region.id}`;
        const rgb = this.color(region.id);
        const color = new THREE.Color(rgb[0] / 255, rgb[1] / 255, rgb[2] / 255);
        const entry = { key, doc: doc.name, label: many ? `${doc.name} #${region.id}` : `#${region.id}`, region, color, rgb };
        // Convex pieces: filled, fanned (they are convex).
        const positions = [];
        let largest = null, largestArea = -1;
        for (const piece of region.convex) {
          const ring = ringPoints(f32(piece));
          for (let i = 2; i < ring.length; ++i) positions.push(...ring[0].toArray(), ...ring[i - 1].toArray(), ...ring[i].toArray());
          const area = new THREE.Vector3();
          for (let i = 2; i < ring.length; ++i) {
            area.add(new THREE.Vector3().crossVectors(ring[i - 1].clone().sub(ring[0]), ring[i].clone().sub(ring[0])));
          }
          if (area.length() > largestArea) { largestArea = area.length(); largest = ring; }
        }
        entry.anchor = largest ? largest.reduce((s, p) => s.add(p), new THREE.Vector3()).divideScalar(largest.length)
          : new THREE.Vector3(...region.centroid);
        if (positions.length) {
          const geometry = new THREE.BufferGeometry();
          geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
          const material = new THREE.MeshBasicMaterial({ color, transparent: true, opacity: 0.55, side: THREE.DoubleSide,
            depthWrite: false, polygonOffset: true, polygonOffsetFactor: -1, polygonOffsetUnits: -1 });
          entry.convex = new THREE.Mesh(geometry, material);
          entry.convex.userData.key = key;
          entry.convex.renderOrder = 1;
          this.regionGroups.convex.add(entry.convex);
          this.pickables.push(entry.convex);
        }
        // Concave boundary and holes: outlines; and an invisible fill to pick regions by their outline.
        const boundary = ringPoints(f32(region.boundary));
        const holes = region.holes.map((h) => ringPoints(f32(h)));
        const lineMaterial = new THREE.LineBasicMaterial({ color });
        entry.lineMaterial = lineMaterial;
        entry.lines = [];
        for (const ring of [boundary, ...holes]) {
          if (ring.length < 2) continue;
          const line = new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(ring), lineMaterial);
          line.raycast = () => {};
          line.renderOrder = 2;
          entry.lines.push(line);
          this.regionGroups.boundary.add(line);
          for (const p of ring) { this.bounds.expandByPoint(p); this.regionBounds.expandByPoint(p); }
        }
        if (boundary.length >= 3) {
          const { u, v } = planeBasis(region.normal);
          const flat = (ring) => ring.map((p) => new THREE.Vector2(p.dot(u), p.dot(v)));
          const triangles = THREE.ShapeUtils.triangulateShape(flat(boundary), holes.filter((h) => h.length >= 3).map(flat));
          const all = [boundary, ...holes.filter((h) => h.length >= 3)].flat();
          const fillPositions = [];
          for (const t of triangles) for (const k of t) fillPositions.push(...all[k].toArray());
          const geometry = new THREE.BufferGeometry();
          geometry.setAttribute('position', new THREE.Float32BufferAttribute(fillPositions, 3));
          entry.fill = new THREE.Mesh(geometry, new THREE.MeshBasicMaterial({ visible: false, side: THREE.DoubleSide }));
          entry.fill.userData.key = key;
          this.regionGroups.fill.add(entry.fill);
          this.pickables.push(entry.fill);
        }
        // Normal: an arrow from the centroid, as long as the region is wide (within limits).
        const length = Math.min(Math.max(Math.sqrt(region.area) * 0.5, 0.1), 2);
        entry.arrow = new THREE.ArrowHelper(new THREE.Vector3(...region.normal).normalize(), entry.anchor, length,
          color.getHex(), length * 0.25, length * 0.12);
        this.regionGroups.normals.add(entry.arrow);
        this.regions.push(entry);
      }
    });
    this.byKey = new Map(this.regions.map((r) => [r.key, r]));
  }

  buildMeshes() {
    this.meshGroup = new THREE.Group();
    this.scene.add(this.meshGroup);
    for (const m of this.data.meshes) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(f32(m.positions), 3));
      geometry.setIndex(new THREE.BufferAttribute(u32(m.indices), 1));
      if (m.colors) geometry.setAttribute('color', new THREE.BufferAttribute(bytes(m.colors), 3, true));
      geometry.computeVertexNormals();
      geometry.computeBoundingBox();
      const material = new THREE.MeshLambertMaterial({ color: m.colors ? 0xffffff : 0xb0b4bc, vertexColors: !!m.colors,
        side: THREE.DoubleSide, transparent: true, opacity: 0.85 });
      const mesh = new THREE.Mesh(geometry, material);
      mesh.raycast = () => {};
      this.meshGroup.add(mesh);
      this.bounds.union(geometry.boundingBox);
    }
  }

  buildTrajectories() {
    this.trajectoryGroup = new THREE.Group();
    this.scene.add(this.trajectoryGroup);
    const size = this.bounds.isEmpty() ? 1 : this.bounds.getSize(new THREE.Vector3()).length();
    const axes = (rowMajor) => {
      const m = new THREE.Matrix4().set(...rowMajor, 0, 0, 0, 1);
      const helper = new THREE.AxesHelper(Math.max(size * 0.03, 0.1));
      helper.matrixAutoUpdate = false;
      helper.matrix.copy(m);
      this.trajectoryGroup.add(helper);
    };
    for (const t of this.data.trajectories) {
      const poses = f32(t.poses);
      const points = [];
      for (let k = 0; k + 11 < poses.length; k += 12) points.push(new THREE.Vector3(poses[k + 3], poses[k + 7], poses[k + 11]));
      if (points.length > 1) {
        const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(points), new THREE.LineBasicMaterial({ color: 0xffd23f }));
        this.trajectoryGroup.add(line);
      }
      points.forEach((p) => this.bounds.expandByPoint(p));
      if (points.length) axes(Array.from(poses.subarray(poses.length - 12)));
    }
    for (const c of this.data.clouds) if (c.sensor) axes(c.sensor);
  }

  buildLegend() {
    const rows = $('legend-rows');
    $('legend-title').textContent = `Regions (${this.regions.length})`;
    if (!this.regions.length) $('legend').style.display = 'none';
    const fmt = (x) => { const t = (Math.abs(x) < 0.005 ? 0 : x).toFixed(2); return x >= 0 || t === '0.00' ? ' ' + t : t; };
    for (const entry of this.regions) {
      const row = document.createElement('div');
      row.className = 'region-row';
      row.dataset.key = entry.key;
      row.dataset.id = entry.region.id;
      const n = entry.region.normal;
      row.innerHTML = `<span class="swatch" style="background:rgb(${entry.rgb.join(',')})"></span>` +
        `<span class="id"></span><span class="area">${entry.region.area.toFixed(3)} m²</span>` +
        `<span class="normal">(${fmt(n[0])}, ${fmt(n[1])}, ${fmt(n[2])})</span>`;
      row.querySelector('.id').textContent = entry.label;
      row.addEventListener('mouseenter', () => this.setHover(entry.key));
      row.addEventListener('mouseleave', () => this.setHover(null));
      row.addEventListener('click', () => this.select(entry.key));
      entry.row = row;
      rows.appendChild(row);
    }
  }

  fitCamera() {
    const box = !this.regionBounds.isEmpty() ? this.regionBounds.clone().expandByScalar(0.15 * this.regionBounds.getSize(new THREE.Vector3()).length())
      : !this.bounds.isEmpty() ? this.bounds : new THREE.Box3(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
    const center = box.getCenter(new THREE.Vector3());
    const radius = Math.max(box.getSize(new THREE.Vector3()).length() * 0.5, 0.5);
    this.camera.position.copy(center).add(new THREE.Vector3(-0.6, -1.0, 1.1).normalize().multiplyScalar(radius * 1.9));
    this.camera.near = radius * 0.002;
    this.camera.far = radius * 50;
    this.controls.target.copy(center);
    this.controls.update();
  }

  bindUi() {
    $('color-by').addEventListener('change', (e) => this.colorPoints(e.target.value));
    const toggle = (id, object) => $(id).addEventListener('change', (e) => { object.visible = e.target.checked; this.requestRender(); });
    const pointsGroup = { set visible(v) { for (const c of this.viewer.clouds) c.points.visible = v; }, viewer: this };
    toggle('show-points', pointsGroup);
    toggle('show-convex', this.regionGroups.convex);
    toggle('show-boundary', this.regionGroups.boundary);
    toggle('show-normals', this.regionGroups.normals);
    toggle('show-meshes', this.meshGroup);
    toggle('show-trajectory', this.trajectoryGroup);
    $('point-size').addEventListener('input', (e) => { this.pointsMaterial.size = Number(e.target.value); this.requestRender(); });
    const canvas = this.renderer.domElement;
    let down = null;
    canvas.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    canvas.addEventListener('pointerup', (e) => {
      if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 5) this.select(this.pick(e.clientX, e.clientY));
      down = null;
    });
    canvas.addEventListener('pointermove', (e) => { if (!e.buttons) this.setHover(this.pick(e.clientX, e.clientY)); });
    canvas.addEventListener('pointerleave', () => this.setHover(null));
  }

  // The key of the region under the pixel (CSS coordinates), or null.
  pick(x, y) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((x - rect.left) / rect.width) * 2 - 1, -((y - rect.top) / rect.height) * 2 + 1);
    const raycaster = new THREE.Raycaster();
    raycaster.setFromCamera(ndc, this.camera);
    const visible = this.pickables.filter((m) => (m === this.byKey.get(m.userData.key).convex ? this.regionGroups.convex.visible : true));
    const hit = raycaster.intersectObjects(visible, false)[0];
    return hit ? hit.object.userData.key : null;
  }

  // Where region @p key's largest convex piece's centre is on screen (CSS pixels).
  screenPoint(key) {
    const entry = this.byKey.get(key);
    if (!entry) return null;
    const p = entry.anchor.clone().project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return { x: rect.left + (p.x + 1) / 2 * rect.width, y: rect.top + (1 - p.y) / 2 * rect.height };
  }

  setHover(key) {
    if (key === this.hovered) return;
    if (this.hovered) this.byKey.get(this.hovered).row?.classList.remove('hover');
    this.hovered = key;
    if (key) this.byKey.get(key).row?.classList.add('hover');
    this.showInfo(key || this.selected);
    this.restyle();
  }

  select(key) {
    if (this.selected) this.byKey.get(this.selected).row?.classList.remove('selected');
    this.selected = key;
    if (key) {
      const row = this.byKey.get(key).row;
      row.classList.add('selected');
      row.scrollIntoView({ block: 'nearest' });
    }
    this.showInfo(key);
    this.restyle();
  }

  showInfo(key) {
    const body = $('info-body');
    if (!key) { body.textContent = 'hover or click a region'; return; }
    const { region, doc } = this.byKey.get(key);
    const fixed = (x) => (Math.abs(x) < 0.0005 ? 0 : x).toFixed(3);
    const n = region.normal.map(fixed).join(', ');
    const c = region.centroid.map(fixed).join(', ');
    body.innerHTML = '';
    const line = (name, value, field) => {
      const div = document.createElement('div');
      div.innerHTML = `<span>${name}</span> <span class="value"></span>`;
      div.querySelector('.value').textContent = value;
      div.querySelector('.value').dataset.field = field;
      body.appendChild(div);
    };
    line('region', `${region.id} (${region.kind}) in ${doc}`, 'id');
    line('area', `${region.area.toFixed(3)} m²`, 'area');
    line('normal', `(${n})`, 'normal');
    line('centroid', `(${c}) m`, 'centroid');
    line('points', String(region.num_points), 'points');
    line('pieces', `${region.convex.length} convex, ${region.holes.length} holes`, 'pieces');
  }

  restyle() {
    for (const entry of this.regions) {
      const active = entry.key === this.selected || entry.key === this.hovered;
      // The active region is drawn over the points so that it stands out.
      if (entry.convex) {
        entry.convex.material.opacity = active ? 0.9 : 0.55;
        entry.convex.material.depthTest = !active;
        entry.convex.renderOrder = active ? 3 : 1;
      }
      entry.lineMaterial.color.set(active ? 0xffffff : entry.color);
      entry.lineMaterial.depthTest = !active;
      for (const line of entry.lines) line.renderOrder = active ? 4 : 2;
    }
    this.requestRender();
  }

  resize() {
    const width = window.innerWidth, height = window.innerHeight;
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  requestRender() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; this.renderer.render(this.scene, this.camera); this.frames = (this.frames || 0) + 1; });
  }
}

loadScene()
  .then((scene) => {
    if (scene.format !== 'planemap.viewer/1') throw new Error(`unknown scene format ${scene.format}`);
    const viewer = new Viewer(scene);
    // For scripts and tests: the viewer's state and the pieces that a person would click.
    window.planemapViewer = {
      ready: true,
      regionCount: viewer.regions.length,
      pick: (x, y) => viewer.pick(x, y),
      screenPoint: (key) => viewer.screenPoint(key),
      select: (key) => viewer.select(key),
      keys: () => viewer.regions.map((r) => r.key),
      frames: () => viewer.frames || 0,
      viewer,
    };
  })
  .catch((error) => {
    $('error').style.display = 'block';
    $('error').textContent = `planemap viewer: ${error.message}`;
    window.planemapViewer = { ready: false, error: String(error) };
    console.error(error);
  });
