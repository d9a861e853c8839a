// The studio page: a scan's image pyramid (OpenLayers), the perspective view of a region
// (perspective.js), the 3D view of the points (cloud3d.js), picking, seeded fits (their region
// drawn as it grows: live_fit.js), the feature
// model's edits (the plane's tools and move, rotate, resize, delete in tools.js) and long jobs
// (jobs.js). Every action is one call of the studio's HTTP API (tools/studio/README.md); the
// page holds no modelling logic: it turns clicks into web-map pixels and shows the answers.
import Map from 'ol/Map.js';
import View from 'ol/View.js';
import TileLayer from 'ol/layer/Tile.js';
import VectorLayer from 'ol/layer/Vector.js';
import XYZ from 'ol/source/XYZ.js';
import VectorSource from 'ol/source/Vector.js';
import TileGrid from 'ol/tilegrid/TileGrid.js';
import Projection from 'ol/proj/Projection.js';
import Feature from 'ol/Feature.js';
import LineString from 'ol/geom/LineString.js';
import Point from 'ol/geom/Point.js';
import DragBox from 'ol/interaction/DragBox.js';
import DragPan from 'ol/interaction/DragPan.js';
import {Style, Stroke, Circle, Fill} from 'ol/style.js';
import {always} from 'ol/events/condition.js';
import {api, setToken, hasToken} from './api.js';
import {PerspectiveView, cameraOfRegion} from './perspective.js';
import {ModelTools} from './tools.js';
import {Jobs} from './jobs.js';
import {LiveFit} from './live_fit.js';

const $ = (id) => document.getElementById(id);
const state = {scans: [], scan: null, kind: 'reflectance', fit: null, selected: new Set(),
               features: [], map: null, busy: 0};
let tools = null, jobs = null, live = null;

function status(text, error = false) {
  $('status').textContent = text;
  $('status').className = error ? 'error' : '';
}

// Runs one call with the status line showing it; errors are shown, not thrown.
async function run(label, work) {
  state.busy++;
  document.body.dataset.busy = state.busy;
  status(label + ' ...');
  const started = performance.now();
  try {
    const result = await work();
    status(`${label}: ${Math.round(performance.now() - started)} ms`);
    return result;
  } catch (e) {
    status(`${label}: ${e.message}`, true);
    return null;
  } finally {
    state.busy--;
    document.body.dataset.busy = state.busy;
  }
}

// ---- the map: web-map pixels of the scan's deepest zoom, y down (OpenLayers' y is up) ----

const outlineStyle = new Style({stroke: new Stroke({color: '#ff2828', width: 2})});
const seedStyle = new Style({stroke: new Stroke({color: '#28c8ff', width: 2})});
const pickStyle = new Style({image: new Circle({radius: 5, fill: new Fill({color: '#ffd000'}),
                                                 stroke: new Stroke({color: '#000', width: 1})})});

function buildMap(scan) {
  const maxZoom = scan.pyramid.max_zoom;
  const n = 256 * 2 ** maxZoom;
  const extent = [0, -n, n, 0];
  const projection = new Projection({code: 'asbuilt-web-map-' + maxZoom, units: 'pixels', extent});
  const resolutions = [];
  for (let z = 0; z <= maxZoom; ++z) resolutions.push(2 ** (maxZoom - z));
  const tileGrid = new TileGrid({origin: [0, 0], resolutions, tileSize: 256, extent});
  const source = new XYZ({
    projection, tileGrid, wrapX: false, interpolate: false,
    tileUrlFunction: ([z, x, y]) => `/api/tiles/${scan.id}/${state.kind}/${z}/${x}/${y}.png`,
  });
  source.on('tileloadend', () => { document.body.dataset.tilesLoaded =
    Number(document.body.dataset.tilesLoaded || 0) + 1; });
  const overlay = new VectorSource();
  const marks = new VectorSource();
  if (state.map) state.map.setTarget(null);
  const [x0, y0, x1, y1] = scan.pyramid.extent;
  const view = new View({projection, extent, resolutions: resolutions.concat([0.5, 0.25]),
                         constrainOnlyCenter: true});
  const map = new Map({
    target: 'map',
    layers: [new TileLayer({source}), new VectorLayer({source: live.source}),
             new VectorLayer({source: overlay, style: outlineStyle}),
             new VectorLayer({source: marks}), new VectorLayer({source: tools.source})],
    view,
  });
  view.fit([x0, -y1, x1, -y0]);
  map.on('singleclick', (e) => {
    if (mode() === 'pick') pickAt(e.coordinate);
    if (mode() === 'trace') tools.traceAt(e.coordinate);
  });
  const box = new DragBox({condition: always});
  box.on('boxend', () => {
    if (mode() === 'seed') fitBox(box.getGeometry().getExtent());
    if (mode() === 'region') openRegion(box.getGeometry().getExtent());
  });
  map.addInteraction(box);
  // A drag draws the seed rectangle in seed mode and pans otherwise.
  const pan = map.getInteractions().getArray().find((i) => i instanceof DragPan);
  const dragging = () => mode() === 'seed' || mode() === 'region';
  const applyMode = () => { box.setActive(dragging()); pan?.setActive(!dragging()); };
  for (const radio of document.querySelectorAll('input[name=mode]'))
    radio.addEventListener('change', applyMode);
  applyMode();
  state.map = map;
  state.source = source;
  state.overlay = overlay;
  state.marks = marks;
  state.maxZoom = maxZoom;
}

function mode() {
  return document.querySelector('input[name=mode]:checked').value;
}

// ---- picking and fitting ----

async function pickAt(coordinate) {
  const [x, y] = [coordinate[0], -coordinate[1]];
  const answer = await run('pick', () =>
    api.get(`/api/pick?scan=${state.scan.id}&zoom=${state.maxZoom}&x=${x}&y=${y}`));
  if (!answer) return;
  state.marks.clear();
  state.marks.addFeature(new Feature({geometry: new Point(coordinate), style: pickStyle}));
  state.marks.getFeatures()[0].setStyle(pickStyle);
  const p = answer;
  $('pick').textContent = p.scanner
    ? `scanner ${p.scanner.map((v) => v.toFixed(4)).join(' ')}\n` +
      `world   ${p.world.map((v) => v.toFixed(4)).join(' ')}\n` +
      `range ${p.range.toFixed(4)} m  intensity ${p.intensity.toFixed(4)}\n` +
      `cell ${p.cell.join(' ')}  azimuth ${p.azimuth.toFixed(4)}° zenith ${p.zenith.toFixed(4)}°`
    : `no return near azimuth ${p.azimuth.toFixed(4)}° zenith ${p.zenith.toFixed(4)}°`;
  $('pick').dataset.json = JSON.stringify(answer);
  if (p.world) $('rotate-about').value = p.world.map((v) => v.toFixed(4)).join(',');
}

async function fitBox(extent) {
  const [x0, y0, x1, y1] = [extent[0], -extent[3], extent[2], -extent[1]];
  state.marks.clear();
  const ring = [[extent[0], extent[1]], [extent[2], extent[1]], [extent[2], extent[3]],
                [extent[0], extent[3]], [extent[0], extent[1]]];
  const seed = new Feature({geometry: new LineString(ring)});
  seed.setStyle(seedStyle);
  state.marks.addFeature(seed);
  const type = $('fit-type').value === 'auto' ? '' : `&type=${$('fit-type').value}`;
  const query = `scan=${state.scan.id}&zoom=${state.maxZoom}&x0=${x0}&y0=${y0}&x1=${x1}&y1=${y1}` +
    type;
  // Where the page may start jobs the region is drawn as it grows (live_fit.js); else at once.
  live.clear();
  const answer = await run('fit', () => state.writable ? live.run(query, state.maxZoom)
                                                       : api.get(`/api/fit?${query}`));
  state.fit = answer;
  $('make-pipe').disabled = !answer || answer.fit.type !== 'cylinder' || !hasToken();
  tools.update();
  if (!answer) { $('fit').textContent = $('status').textContent; return; }
  const f = answer.fit;
  const size = f.standard ? ` ${f.standard.name} (${f.standard.standard})` : '';
  $('fit').textContent =
    `${f.type}${size}: rms ${(f.rms * 1000).toFixed(2)} mm, ${f.inliers} inliers\n` +
    `seed cells ${answer.seed_rect.join(',')}, ${f.vertices} grown`;
  $('fit').dataset.json = JSON.stringify(answer);
}

// ---- the views ----

const context = {scan: () => state.scan, kind: () => state.kind, run, api};
let perspective = null, cloud = null;

function showPanel(name, render = true) {
  for (const panel of ['map', 'perspective', 'cloud']) $(panel).hidden = panel !== name;
  for (const tab of document.querySelectorAll('#tabs button'))
    tab.classList.toggle('on', tab.dataset.panel === name);
  document.body.dataset.panel = name;
  if (name === 'map') state.map?.updateSize();
  if (name === 'cloud') return openCloud();
  if (name === 'perspective' && render && !$('view-img').dataset.loaded) return perspective.render();
  return null;
}

// The 3D view's code (three.js) is loaded when it is first opened.
async function openCloud() {
  if (!cloud) {
    const {CloudView} = await import('./cloud3d.js');
    cloud ??= new CloudView(context);
  }
  return cloud.open();
}

// A region dragged on the image: its perspective view (seed 000 §3.2).
async function openRegion(extent) {
  const [x0, y0, x1, y1] = [extent[0], -extent[3], extent[2], -extent[1]];
  showPanel('perspective', false);
  const [w, h] = perspective.size();
  await perspective.open(cameraOfRegion(x0, y0, x1, y1, state.maxZoom, w, h));
}

// ---- the model ----

async function refreshModel() {
  const model = await run('model', () => api.get('/api/model'));
  if (!model) return;
  state.features = model.features || [];
  const ids = new Set(state.features.map((f) => f.id));
  for (const id of [...state.selected]) if (!ids.has(id)) state.selected.delete(id);
  const list = $('features');
  list.replaceChildren();
  for (const f of state.features) {
    const item = document.createElement('li');
    const box = document.createElement('input');
    box.type = 'checkbox';
    box.dataset.id = f.id;
    box.checked = state.selected.has(f.id);
    box.addEventListener('change', () => {
      if (box.checked) state.selected.add(f.id); else state.selected.delete(f.id);
      updateButtons();
    });
    item.append(box, ` #${f.id} ${f.name || f.type}`);
    list.append(item);
  }
  list.dataset.version = model.version;
  updateButtons();
  const outlines = await run('outlines', () => api.get(`/api/model/outlines?scan=${state.scan.id}`));
  if (!outlines) return;
  state.overlay.clear();
  const scale = 2 ** (state.maxZoom - outlines.zoom);
  for (const line of outlines.polylines)
    state.overlay.addFeature(new Feature({geometry: new LineString(
      line.map(([x, y]) => [x * scale, -y * scale]))}));
  list.dataset.outlines = outlines.polylines.length;
  await cloud?.refreshModel();
  if (!$('perspective').hidden) await perspective.render();
}

function updateButtons() {
  const writable = hasToken();
  $('connect').disabled = !writable || state.selected.size !== 2;
  $('copy').disabled = !writable || state.selected.size === 0;
  for (const id of ['undo', 'redo']) $(id).disabled = !writable;
  tools?.update();
}

async function edit(label, path, body) {
  const answer = await run(label, () => api.post(path, body));
  if (!answer) return;
  $('edit').textContent = `${label}: version ${answer.version?.id ?? answer.head}` +
    (answer.features ? `, features ${answer.features.map((f) => '#' + f.id).join(' ')}` : '');
  $('edit').dataset.json = JSON.stringify(answer);
  await refreshModel();
}

// After a job that writes: the scans' kinds (detect adds labels), their tiles and the model.
async function afterJob() {
  const listing = await run('scans', () => api.get('/api/scans'));
  if (listing) {
    state.scans = listing.scans;
    const scan = state.scans.find((s) => s.id === state.scan?.id);
    if (scan) {
      state.scan = scan;
      $('kind').replaceChildren(...scan.kinds.map((k) => new Option(k, k)));
      $('kind').value = state.kind;
    }
  }
  state.source?.refresh();
  await refreshModel();
}

async function exportStep() {
  const bytes = await run('export STEP', () => api.bytes('/api/model/export.step'));
  if (!bytes) return;
  const link = document.createElement('a');
  link.href = URL.createObjectURL(new Blob([bytes], {type: 'application/step'}));
  link.download = `${$('archive').textContent || 'model'}.step`;
  document.body.append(link);
  link.click();
  link.remove();
}

// ---- start ----

async function chooseScan(id) {
  state.scan = state.scans.find((s) => String(s.id) === String(id));
  const kinds = $('kind');
  kinds.replaceChildren(...state.scan.kinds.map((k) => new Option(k, k)));
  if (!state.scan.kinds.includes(state.kind)) state.kind = 'reflectance';
  kinds.value = state.kind;
  if (!state.scan.pyramid) { status(`scan ${state.scan.name} has no web map`, true); return; }
  buildMap(state.scan);
  await refreshModel();
  if (!$('cloud').hidden) await openCloud();
}

async function start() {
  const fragment = new URLSearchParams(location.hash.slice(1));
  if (fragment.get('token')) setToken(fragment.get('token'));
  // The scan list, the server's description and the jobs asked at once; the map (and its first
  // tiles) waits for the scan list only, not for the other answers or a round trip after them.
  const scansAsked = run('scans', () => api.get('/api/scans'));
  const serverAsked = run('server', () => api.get('/api/server'));
  perspective = new PerspectiveView(context);
  tools = new ModelTools({state, run, edit});
  live = new LiveFit();
  jobs = new Jobs({status, scans: () => state.scans, written: afterJob});
  const jobsLoaded = run('jobs', () => jobs.load());
  const listing = await scansAsked;
  if (!listing) return;
  state.scans = listing.scans;
  $('scan').replaceChildren(...state.scans.map((s) => new Option(`${s.id} ${s.name}`, s.id)));
  const shown = state.scans.length ? chooseScan(state.scans[0].id) : null;
  $('scan').addEventListener('change', (e) => chooseScan(e.target.value));
  $('kind').addEventListener('change', (e) => {
    state.kind = e.target.value;
    state.source.refresh();
    if (!$('perspective').hidden) perspective.render();
  });
  $('make-pipe').addEventListener('click', () =>
    edit('make pipe', '/api/model/from-fit', {surface: state.fit.fit, as: 'pipe'}));
  $('connect').addEventListener('click', () =>
    edit('connect', '/api/model/connect', {ids: [...state.selected].sort((a, b) => a - b)}));
  $('copy').addEventListener('click', () => edit('copy', '/api/model/copy', {
    ids: [...state.selected].sort((a, b) => a - b),
    step: $('copy-step').value.split(',').map(Number)}));
  $('undo').addEventListener('click', () => edit('undo', '/api/model/undo', {}));
  $('redo').addEventListener('click', () => edit('redo', '/api/model/redo', {}));
  $('export').addEventListener('click', exportStep);
  for (const tab of document.querySelectorAll('#tabs button'))
    tab.addEventListener('click', () => showPanel(tab.dataset.panel));
  const server = await serverAsked;
  if (!server) return;
  $('archive').textContent = server.archive;
  state.writable = server.writable && hasToken();
  $('access').textContent = server.writable ? (hasToken() ? 'writable' : 'writable (no token)')
                                            : 'read-only';
  await jobsLoaded;
  await shown;
  document.body.dataset.ready = 'true';
}

// For scripted sessions (the browser test): where a web-map pixel of the deepest zoom is on the
// screen, so a script clicks and drags where a person would.
window.studio = {
  screenOf(x, y) {
    const [px, py] = state.map.getPixelFromCoordinate([x, -y]);
    const r = $('map').getBoundingClientRect();
    return [r.left + px, r.top + py];
  },
  get maxZoom() { return state.maxZoom; },
  // Shows the web-map rectangle x0, y0, x1, y1 of the deepest zoom.
  fit([x0, y0, x1, y1]) { state.map.updateSize(); state.map.getView().fit([x0, -y1, x1, -y0]); },
};

start();
