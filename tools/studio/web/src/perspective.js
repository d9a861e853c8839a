// The perspective view of a region (seed 000 §3.2, Fig 6): the PNG of `GET /api/view`, which is
// the RenderView of `asbuilt view --yaw --pitch --fov --size --stretch-tiles 256 [--model]`, with
// the model's outlines drawn by the server. The page only turns a region of the web map, or a
// drag on the view, into the camera's yaw, pitch and field of view.
import {api} from './api.js';

const $ = (id) => document.getElementById(id);
const degrees = (radians) => radians * 180 / Math.PI;
const round2 = (v) => Math.round(v * 100) / 100;

// The direction of a web-map pixel of zoom `zoom` (index/projection.cpp web_map::AnglesAt):
// azimuth in (−180°, 180°], latitude (90° − zenith) in degrees.
function anglesOfPixel(x, y, zoom) {
  const n = 256 * 2 ** zoom;
  let azimuth = Math.PI - 2 * Math.PI * x / n;
  azimuth = Math.atan2(Math.sin(azimuth), Math.cos(azimuth));
  const latitude = Math.atan(Math.sinh(Math.PI * (1 - 2 * y / n)));
  return [degrees(azimuth), degrees(latitude)];
}

// The camera that frames the web-map rectangle (x0, y0)–(x1, y1) of zoom `zoom` in a view of
// width × height pixels: looking at its middle, the field of view its wider side needs.
export function cameraOfRegion(x0, y0, x1, y1, zoom, width, height) {
  const [a0, l0] = anglesOfPixel(Math.min(x0, x1), Math.min(y0, y1), zoom);
  const [a1, l1] = anglesOfPixel(Math.max(x0, x1), Math.max(y0, y1), zoom);
  let span = a0 - a1;  // azimuth grows to the left of the map
  if (span < 0) span += 360;
  const yaw = a1 + span / 2;
  const pitch = (l0 + l1) / 2;
  const rad = Math.PI / 180;
  const across = 2 * Math.atan(Math.tan(span * Math.cos(pitch * rad) * rad / 2));
  const up = 2 * Math.atan(Math.tan(Math.abs(l0 - l1) * rad / 2) * width / height);
  const fov = Math.min(150, Math.max(1, degrees(Math.max(across, up))));
  return {yaw: round2(yaw > 180 ? yaw - 360 : yaw), pitch: round2(pitch), fov: round2(fov)};
}

export class PerspectiveView {
  constructor(context) {
    this.context = context;  // {scan(), kind(), run(label, work)}
    this.image = $('view-img');
    this.url = null;
    this.asked = 0;
    $('view-render').addEventListener('click', () => this.render());
    $('view-model').addEventListener('change', () => this.render());
    // A drag turns the camera: the content follows the pointer.
    let from = null;
    this.image.addEventListener('pointerdown', (e) => { from = [e.clientX, e.clientY]; });
    window.addEventListener('pointerup', (e) => {
      if (!from) return;
      const [dx, dy] = [e.clientX - from[0], e.clientY - from[1]];
      from = null;
      if (Math.abs(dx) + Math.abs(dy) < 3) return;
      const width = this.image.clientWidth || 1;
      const fov = Number($('view-fov').value);
      $('view-yaw').value = round2(Number($('view-yaw').value) + dx / width * fov);
      $('view-pitch').value = round2(Math.max(-89, Math.min(89,
        Number($('view-pitch').value) + dy / width * fov)));
      this.render();
    });
  }

  // The view's size: the panel's, within 160 × 120 .. 1600 × 1000 pixels.
  size() {
    const r = this.image.parentElement.getBoundingClientRect();
    const w = Math.round(Math.min(1600, Math.max(160, r.width)));
    const h = Math.round(Math.min(1000, Math.max(120, r.height - 30)));
    return [w, h];
  }

  open(camera) {
    $('view-yaw').value = camera.yaw;
    $('view-pitch').value = camera.pitch;
    $('view-fov').value = camera.fov;
    return this.render();
  }

  async render() {
    const scan = this.context.scan();
    if (!scan) return;
    const [w, h] = this.size();
    const model = $('view-model').checked ? '&model=1' : '';
    const url = `/api/view?scan=${scan.id}&yaw=${$('view-yaw').value}` +
      `&pitch=${$('view-pitch').value}&fov=${$('view-fov').value}&size=${w}x${h}` +
      `&kind=${this.context.kind()}${model}`;
    const asked = ++this.asked;
    const bytes = await this.context.run('view', () => api.bytes(url));
    if (!bytes || asked !== this.asked) return;  // a newer view was asked for meanwhile
    if (this.url) URL.revokeObjectURL(this.url);
    this.url = URL.createObjectURL(new Blob([bytes], {type: 'image/png'}));
    await new Promise((resolve) => { this.image.onload = resolve; this.image.src = this.url; });
    this.image.dataset.url = url;
    this.image.dataset.loaded = Number(this.image.dataset.loaded || 0) + 1;
  }
}
