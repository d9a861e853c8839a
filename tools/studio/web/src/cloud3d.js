// The 3D views (three.js), switchable as seed 000's Fig 3 views are:
// - scan: a scan's points streamed from the archive by level of detail as a point-cloud viewer
//   does — the scan's world box is cut into blocks, each fetched from `GET /api/points`
//   (QueryPointsInBox, the query API's `points` call) with a decimation step chosen by the
//   block's distance from the camera, coarse everywhere first, finer for the blocks near the
//   camera whenever it stops — or, with "mesh", its grid mesh streamed by blocks of tiles round
//   the cell the scanner sees in the direction the camera looks (mesh3d.js);
// - spherical (Fig 3c): the scan's image on a sphere round the scanner, seen from it
//   (spherical.js);
// - world (Fig 3d): every scan's points in the world frame, one tint per scan.
// Each draws the model's outlines (`GET /api/model/lines`, the world polylines `image --model`
// projects) among them.
import * as THREE from 'three';
import {OrbitControls} from 'three/examples/jsm/controls/OrbitControls.js';
import {blocksAround, fetchMeshBlock} from './mesh3d.js';
import {buildSphericalScene} from './spherical.js';

const $ = (id) => document.getElementById(id);
const BLOCKS = [4, 4, 1];         // blocks along x, y, z of the scan's world box
const COARSE_POINTS = 150000;     // the whole scan's points at level 0
const LEVELS = 3;                 // level L keeps every (step0 / 4^L)-th point
const BLOCK_LIMIT = 400000;       // points of one answer at most

// One answer of /api/points (tools/studio/README.md): "ASPT", count, truncated, 0, the origin as
// three float64, count × float32 xyz relative to it, count × uint8 intensity.
function decodePoints(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (view.getUint32(0, true) !== 0x54505341) throw new Error('not an /api/points answer');
  const count = view.getUint32(4, true);
  const origin = [view.getFloat64(16, true), view.getFloat64(24, true), view.getFloat64(32, true)];
  const xyz = new Float32Array(bytes.buffer.slice(bytes.byteOffset + 40,
                                                  bytes.byteOffset + 40 + count * 12));
  const intensity = bytes.subarray(40 + count * 12, 40 + count * 13);
  return {count, origin, xyz, intensity};
}

// A tint per scan of the world view: hues a golden angle apart, so neighbours differ.
const tintOf = (i) => new THREE.Color().setHSL((0.13 + 0.618034 * i) % 1, 0.7, 0.6);

export class CloudView {
  constructor(context) {
    // {scan(), kind(), run(label, work), api}: the page's api.js handed over rather than imported,
    // so the page's bundle shares no chunk with this one (one request less before the first image).
    this.context = context;
    this.api = context.api;
    this.canvas = $('cloud-canvas');
    this.started = false;
    this.generation = 0;
    this.key = '';
  }

  mode() { return $('cloud-mode').value; }

  // Builds the scene of the chosen view and scan on first open (and when either changes).
  async open() {
    const scan = this.context.scan();
    if (!scan || !scan.bbox_world) return;
    if (!this.started) this.start();
    this.resize();
    const mode = this.mode();
    const key = mode === 'world' ? 'world'
      : mode === 'scan' ? `scan ${scan.id}` : `spherical ${scan.id} ${this.context.kind()}`;
    if (this.key !== key) {
      this.key = key;
      this.canvas.dataset.view = mode;
      if (mode === 'scan') await this.load(scan);
      else if (mode === 'spherical') await this.loadSpherical(scan);
      else await this.loadWorld();
    }
    this.draw();
  }

  // The view's controls, added to the panel's bar: the view, and the mesh of the scan view.
  addControls() {
    const bar = this.canvas.parentElement.querySelector('.bar');
    const select = document.createElement('select');
    select.id = 'cloud-mode';
    for (const [value, label] of [['scan', 'scan (points)'], ['spherical', 'spherical'],
                                  ['world', 'world (every scan)']])
      select.append(new Option(label, value));
    const label = document.createElement('label');
    const mesh = document.createElement('input');
    mesh.type = 'checkbox';
    mesh.id = 'cloud-mesh';
    label.append(mesh, ' mesh');
    bar.prepend(select, label);
    select.addEventListener('change', () => this.open());
    mesh.addEventListener('change', () => this.showMesh());
  }

  start() {
    this.started = true;
    this.addControls();
    this.renderer = new THREE.WebGLRenderer({canvas: this.canvas, antialias: false,
                                             preserveDrawingBuffer: true});
    this.renderer.setClearColor(0x111118);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.05, 5000);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.addEventListener('change', () => this.draw());
    this.controls.addEventListener('end', () => this.refine());
    window.addEventListener('resize', () => { this.resize(); this.draw(); });
  }

  resize() {
    const w = this.canvas.clientWidth || 800, h = this.canvas.clientHeight || 600;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  // Renders at the next frame, once however many changes asked for it (each block of a stream
  // asks: rendering a few hundred thousand triangles on a CPU's WebGL is the slow part).
  draw() {
    if (!this.started || this.frame) return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      this.renderer.render(this.scene, this.camera);
    });
  }

  // Clears the scene and the state of the last view.
  reset() {
    ++this.generation;  // stops a refinement in progress
    this.scene.clear();
    this.blocks = [];
    this.meshBlocks = [];
    this.controls.enableZoom = this.controls.enablePan = true;
    this.camera.fov = 50;
    this.camera.updateProjectionMatrix();
    for (const key of ['settled', 'points', 'levels', 'lines', 'meshTriangles', 'meshBlocks',
                       'sphereTiles', 'worldScans'])
      delete this.canvas.dataset[key];
  }

  async load(scan) {
    this.reset();
    this.scan = scan;
    this.scanId = scan.id;
    const [x0, y0, z0, x1, y1, z1] = scan.bbox_world;
    // Coordinates relative to the box's centre: float32 keeps millimetres near it.
    this.origin = [(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2];
    this.diagonal = Math.hypot(x1 - x0, y1 - y0, z1 - z0);
    this.step0 = Math.max(1, Math.ceil(scan.points / COARSE_POINTS));
    this.blocks = [];
    const size = [(x1 - x0) / BLOCKS[0], (y1 - y0) / BLOCKS[1], (z1 - z0) / BLOCKS[2]];
    for (let i = 0; i < BLOCKS[0]; ++i)
      for (let j = 0; j < BLOCKS[1]; ++j)
        for (let k = 0; k < BLOCKS[2]; ++k) {
          const min = [x0 + i * size[0], y0 + j * size[1], z0 + k * size[2]];
          const max = [min[0] + size[0], min[1] + size[1], min[2] + size[2]];
          this.blocks.push({min, max, level: -1, points: null, count: 0});
        }
    this.lines = new THREE.Group();
    this.cloud = new THREE.Group();
    this.meshes = new THREE.Group();
    this.scene.add(this.lines, this.cloud, this.meshes);
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 0.9);
    sun.position.set(0.4, -0.5, 1);
    this.scene.add(sun);
    const target = new THREE.Vector3(0, 0, 0);
    this.controls.target.copy(target);
    // The scanner's position in the world frame, seen from above and behind it.
    const s = scan.origin_world || this.origin;
    const o = this.local(s);
    this.camera.position.set(o[0] + 0.35 * this.diagonal, o[1] - 0.35 * this.diagonal,
                             o[2] + 0.3 * this.diagonal);
    this.camera.far = this.diagonal * 4;
    this.camera.updateProjectionMatrix();
    this.controls.update();
    await this.refreshModel();
    if ($('cloud-mesh').checked) await this.showMesh();
    else await this.refine();
  }

  // The spherical view of `scan` (spherical.js): the camera at the scanner, turning in place.
  async loadSpherical(scan) {
    this.reset();
    this.scan = scan;
    this.scanId = undefined;  // no points, no outlines of the scan view
    const built = await buildSphericalScene(this.scene, scan, this.context.kind(),
                                            this.context.run, this.api);
    this.camera.position.set(0, 0, 0);
    this.controls.target.set(...built.look.map((v) => 0.01 * v));  // towards the model
    this.controls.enableZoom = this.controls.enablePan = false;
    this.camera.fov = 75;
    this.camera.far = built.radius * 2;
    this.camera.updateProjectionMatrix();
    this.controls.update();
    $('cloud-info').textContent = `spherical: scan ${scan.id} ${scan.name}, ` +
      `${built.tiles} tiles of zoom ${built.zoom} on the sphere, ${built.lines} model lines`;
    this.canvas.dataset.sphereTiles = built.tiles;
    this.canvas.dataset.lines = built.lines;
    this.canvas.dataset.settled = String(++this.generation);
    this.draw();
  }

  // The world view: every scan's points in the world frame, coarse, one tint per scan.
  async loadWorld() {
    this.reset();
    const listing = await this.context.run('scans', () => this.api.get('/api/scans'));
    const scans = (listing?.scans || []).filter((s) => s.bbox_world && s.points > 0);
    if (!scans.length) return;
    const lo = [0, 1, 2].map((a) => Math.min(...scans.map((s) => s.bbox_world[a])));
    const hi = [0, 1, 2].map((a) => Math.max(...scans.map((s) => s.bbox_world[a + 3])));
    this.origin = lo.map((v, a) => (v + hi[a]) / 2);
    this.diagonal = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    const total = scans.reduce((n, s) => n + s.points, 0);
    this.scanId = scans[0].id;  // the model's outlines are the archive's, shown once
    this.lines = new THREE.Group();
    this.cloud = new THREE.Group();
    this.scene.add(this.lines, this.cloud);
    this.camera.position.set(0.45 * this.diagonal, -0.45 * this.diagonal, 0.4 * this.diagonal);
    this.controls.target.set(0, 0, 0);
    this.camera.far = this.diagonal * 4;
    this.camera.updateProjectionMatrix();
    this.controls.update();
    await this.refreshModel();
    const step = Math.max(1, Math.ceil(total / COARSE_POINTS));
    const generation = this.generation;
    for (const [i, s] of scans.entries()) {
      if (generation !== this.generation) return;
      const block = {min: s.bbox_world.slice(0, 3), max: s.bbox_world.slice(3), level: -1,
                     points: null, count: 0, scan: s.id, tint: tintOf(i), step};
      this.blocks.push(block);
      await this.fetchBlock(block, 0);
    }
    $('cloud-info').textContent = `world: ${scans.length} scans, ` +
      `${this.blocks.reduce((n, b) => n + b.count, 0).toLocaleString('en')} points (every ${step}th)`;
    this.canvas.dataset.worldScans = scans.length;
    this.canvas.dataset.settled = String(generation);
  }

  // The scan view's mesh on or off: its blocks round the cell the scanner sees in the direction
  // the camera looks, the points hidden.
  async showMesh() {
    if (this.mode() !== 'scan' || !this.scan) return;
    const on = $('cloud-mesh').checked;
    this.cloud.visible = !on;
    this.meshes.visible = on;
    if (!on) { this.draw(); return this.refine(); }
    const generation = ++this.generation;
    const t = this.controls.target, c = this.camera.position;
    const wanted = blocksAround(this.scan, [t.x - c.x, t.y - c.y, t.z - c.z]);
    const have = new Map(this.meshBlocks.map((b) => [b.rect.join(','), b]));
    // The missing blocks asked for at once (the studio answers a few calls in parallel), each
    // added as it comes.
    const kept = await Promise.all(wanted.map(async (rect) => {
      const block = have.get(rect.join(','));
      if (block) return block;
      const fetched = await fetchMeshBlock(this.scan, rect, this.origin, this.context.run, this.api);
      if (!fetched || generation !== this.generation) return null;
      this.meshes.add(fetched.mesh);
      this.draw();
      return {rect, ...fetched};
    }));
    const drop = (block) => {
      this.meshes.remove(block.mesh);
      block.mesh.geometry.dispose();
      block.mesh.material.dispose();
    };
    if (generation !== this.generation || kept.includes(null)) {  // a newer move took over
      for (const block of kept) if (block && !this.meshBlocks.includes(block)) drop(block);
      return;
    }
    for (const block of this.meshBlocks) if (!kept.includes(block)) drop(block);  // out of reach
    this.meshBlocks = kept;
    const triangles = kept.reduce((n, b) => n + b.triangles, 0);
    $('cloud-info').textContent = `mesh: ${triangles.toLocaleString('en')} triangles in ` +
      `${kept.length} blocks of ${2 * this.scan.tile_size}² cells where the camera looks`;
    this.canvas.dataset.meshTriangles = triangles;
    this.canvas.dataset.meshBlocks = kept.length;
    this.canvas.dataset.settled = String(generation);
    this.draw();
  }

  local(p) { return [p[0] - this.origin[0], p[1] - this.origin[1], p[2] - this.origin[2]]; }

  // The level a block wants: finer the nearer the camera is to its box.
  wanted(block) {
    const c = this.camera.position;  // in the scene's frame: the box's centre at 0
    const camera = [c.x, c.y, c.z];
    let d2 = 0;
    for (let a = 0; a < 3; ++a) {
      const lo = block.min[a] - this.origin[a], hi = block.max[a] - this.origin[a];
      const v = camera[a] < lo ? lo - camera[a] : camera[a] > hi ? camera[a] - hi : 0;
      d2 += v * v;
    }
    const d = Math.sqrt(d2) / this.diagonal;
    return d < 0.15 ? 2 : d < 0.45 ? 1 : 0;
  }

  // Fetches, nearest first, the blocks whose level is below the one they want; a newer refine
  // (the camera moved again) stops an older one between blocks.
  async refine() {
    if (this.mode() !== 'scan' || !this.blocks.length) return;
    if ($('cloud-mesh').checked) return this.showMesh();
    const generation = ++this.generation;
    const distance = (b) => {
      const c = this.camera.position;
      const m = this.local([(b.min[0] + b.max[0]) / 2, (b.min[1] + b.max[1]) / 2,
                            (b.min[2] + b.max[2]) / 2]);
      return Math.hypot(c.x - m[0], c.y - m[1], c.z - m[2]);
    };
    // Every block at level 0 first, then the finer ones by distance.
    for (let level = 0; level < LEVELS; ++level) {
      const todo = this.blocks.filter((b) => b.level < level && this.wanted(b) >= level)
        .sort((a, b) => distance(a) - distance(b));
      for (const block of todo) {
        if (generation !== this.generation) return;
        await this.fetchBlock(block, level);
      }
    }
    if (generation === this.generation) this.canvas.dataset.settled = String(generation);
  }

  async fetchBlock(block, level) {
    const step = block.step || Math.max(1, Math.ceil(this.step0 / 4 ** level));
    const box = [...block.min, ...block.max].map((v) => v.toFixed(4)).join(',');
    const url = `/api/points?scan=${block.scan ?? this.scanId}&box=${box}&step=${step}` +
      `&limit=${BLOCK_LIMIT}`;
    const bytes = await this.context.run('points', () => this.api.bytes(url));
    if (!bytes) return;
    const answer = decodePoints(bytes);
    const shift = this.local(answer.origin);
    const positions = answer.xyz;
    const colours = new Float32Array(answer.count * 3);
    for (let i = 0; i < answer.count; ++i) {
      positions[3 * i] += shift[0];
      positions[3 * i + 1] += shift[1];
      positions[3 * i + 2] += shift[2];
      const g = 0.15 + 0.85 * Math.sqrt(answer.intensity[i] / 255);  // far dark returns lift
      const tint = block.tint || {r: 1, g: 1, b: 1};
      colours[3 * i] = g * tint.r;
      colours[3 * i + 1] = g * tint.g;
      colours[3 * i + 2] = g * tint.b;
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
    const points = new THREE.Points(geometry, new THREE.PointsMaterial(
      {size: 2, sizeAttenuation: false, vertexColors: true}));
    if (block.points) {
      this.cloud.remove(block.points);
      block.points.geometry.dispose();
      block.points.material.dispose();
    }
    block.points = points;
    block.level = level;
    block.count = answer.count;
    this.cloud.add(points);
    this.draw();
    const total = this.blocks.reduce((n, b) => n + b.count, 0);
    const levels = this.blocks.map((b) => b.level);
    $('cloud-info').textContent = `points: ${total.toLocaleString('en')} in ` +
      `${this.blocks.length} blocks (levels ${levels.join('')}; step ${this.step0} at level 0)`;
    this.canvas.dataset.points = total;
    this.canvas.dataset.levels = levels.join('');
  }

  // The model's outlines in the world frame, redrawn after each edit.
  async refreshModel() {
    if (!this.started || this.scanId === undefined) return;
    const answer = await this.context.run('model lines', () => this.api.get('/api/model/lines'));
    if (!answer) return;
    this.lines.clear();
    const material = new THREE.LineBasicMaterial({color: 0xff2828});
    for (const line of answer.polylines) {
      const positions = new Float32Array(line.flatMap((p) => this.local(p)));
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
      this.lines.add(new THREE.Line(geometry, material));
    }
    this.canvas.dataset.lines = answer.polylines.length;
    this.draw();
  }
}
