// The feature tools of the page beyond pipe, elbow and copy: a flange from the fitted plane and
// three rim points, a prism traced on the fitted plane (seed 000 Fig 10, right angles snapped by
// the server within the snap angle), a steel member of a catalogue section behind the fitted
// face of a flange or web between two points clicked on it (its ends), and move, rotate, resize
// and delete of the selected features. Each is one POST of the studio's API (`model from-fit
// --as flange|prism|steel`, `model move|rotate|resize|delete`); the page only collects the points clicked (each where `/api/pick`
// finds the ray meets the fitted plane, in the world frame) and the numbers typed.
import Feature from 'ol/Feature.js';
import LineString from 'ol/geom/LineString.js';
import MultiPoint from 'ol/geom/MultiPoint.js';
import VectorSource from 'ol/source/Vector.js';
import {Style, Stroke, Circle, Fill} from 'ol/style.js';
import {api, hasToken} from './api.js';

const $ = (id) => document.getElementById(id);
const traceStyle = [
  new Style({stroke: new Stroke({color: '#50ff78', width: 2})}),
  new Style({image: new Circle({radius: 4, fill: new Fill({color: '#50ff78'}),
                                stroke: new Stroke({color: '#000', width: 1})}),
             geometry: (f) => new MultiPoint(f.getGeometry().getCoordinates())}),
];
const vector = (id) => $(id).value.split(',').map(Number);

export class ModelTools {
  // ctx: {state, run, edit} of main.js (state.fit, state.selected, state.scan, state.maxZoom).
  constructor(ctx) {
    this.ctx = ctx;
    this.points = [];   // world x, y, z of each point clicked
    this.marks = [];    // their map coordinates
    this.source = new VectorSource();  // the trace, drawn over the image
    const selected = () => [...ctx.state.selected].sort((a, b) => a - b);
    const fromFit = (label, body) => ctx.edit(label, '/api/model/from-fit',
                                              {surface: ctx.state.fit.fit, ...body})
      .then(() => this.clear());
    $('make-flange').addEventListener('click', () => fromFit('make flange', {
      as: 'flange', kind: $('flange-kind').value, rim: this.points.map((p) => p.join(','))}));
    $('make-prism').addEventListener('click', () => fromFit('make prism', {
      as: 'prism', trace: this.points.map((p) => p.join(',')),
      thickness: Number($('prism-thickness').value), snap_degrees: Number($('prism-snap').value)}));
    $('make-steel').addEventListener('click', () => fromFit('make steel', {
      as: 'steel', trace: this.points.map((p) => p.join(',')),
      section: $('steel-section').value, face: $('steel-face').value}));
    $('clear-trace').addEventListener('click', () => this.clear());
    $('move').addEventListener('click', () =>
      ctx.edit('move', '/api/model/move', {ids: selected(), by: vector('move-by')}));
    $('rotate').addEventListener('click', () => ctx.edit('rotate', '/api/model/rotate', {
      ids: selected(), axis: vector('rotate-axis'), about: vector('rotate-about'),
      deg: Number($('rotate-deg').value)}));
    $('resize-up').addEventListener('click', () =>
      ctx.edit('resize', '/api/model/resize', {ids: selected(), step: 1}));
    $('resize-down').addEventListener('click', () =>
      ctx.edit('resize', '/api/model/resize', {ids: selected(), step: -1}));
    $('delete').addEventListener('click', () =>
      ctx.edit('delete', '/api/model/delete', {ids: selected()}));
    this.update();
  }

  // A click of the points tool at a map coordinate: where its ray meets the fitted plane (the
  // pick's intersection with it, `pick --plane`) joins the trace — not the measured point
  // nearest the ray, which is a lattice cell's, a centimetre or more off at grazing angles.
  async traceAt(coordinate) {
    const {state, run} = this.ctx;
    const fit = state.fit?.fit;
    if (fit?.type !== 'plane') { $('trace').textContent = 'fit a plane first'; return; }
    const [x, y] = [coordinate[0], -coordinate[1]];
    const plane = [...fit.normal, fit.offset].join(',');
    const p = await run('point', () => api.get(
      `/api/pick?scan=${state.scan.id}&zoom=${state.maxZoom}&x=${x}&y=${y}&plane=${plane}`));
    if (!p) return;
    if (!p.surface) { $('trace').textContent = 'the ray misses the plane'; return; }
    this.points.push(p.surface.world);
    this.marks.push(coordinate);
    this.show();
  }

  clear() {
    this.points = [];
    this.marks = [];
    this.show();
  }

  show() {
    this.source.clear();
    if (this.marks.length) {
      const ring = this.marks.length > 2 ? [...this.marks, this.marks[0]] : this.marks;
      const line = new Feature({geometry: new LineString(ring)});
      line.setStyle(traceStyle);
      this.source.addFeature(line);
    }
    $('trace').textContent = this.points.length
      ? this.points.map((p, i) => `${i + 1}: ${p.map((v) => v.toFixed(3)).join(' ')}`).join('\n')
      : 'fit a plane, then click points on it with the points tool';
    $('trace').dataset.json = JSON.stringify(this.points);
    this.update();
  }

  // Which tools apply: the plane's to a fitted plane and enough points, the edits to a selection.
  update() {
    const writable = hasToken();
    const plane = this.ctx.state.fit?.fit?.type === 'plane';
    $('make-flange').disabled = !writable || !plane || this.points.length !== 3;
    $('make-prism').disabled = !writable || !plane || this.points.length < 3;
    $('make-steel').disabled = !writable || !plane || this.points.length !== 2;
    const none = this.ctx.state.selected.size === 0;
    for (const id of ['move', 'rotate', 'resize-up', 'resize-down', 'delete'])
      $(id).disabled = !writable || none;
  }
}
