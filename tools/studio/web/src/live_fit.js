// The seeded fit as a long job (POST /api/fit, then GET /api/jobs/ID): the region drawn over the
// image as it grows from the seed rectangle (seed 000 §4) — the rectangles of web-map pixels the
// job's poll answers, from the region's cells the fit job tells — and, once fitted, the region
// the surface was fitted to; cancel stops the growth. The answer is the one GET /api/fit gives
// (`asbuilt fit --json`'s), so making a feature of it is the same call either way.
import Feature from 'ol/Feature.js';
import Polygon from 'ol/geom/Polygon.js';
import VectorSource from 'ol/source/Vector.js';
import {Style, Fill} from 'ol/style.js';
import {api} from './api.js';

const $ = (id) => document.getElementById(id);
const growingStyle = new Style({fill: new Fill({color: 'rgba(40, 200, 255, 0.4)'})});
const fittedStyle = new Style({fill: new Fill({color: 'rgba(80, 255, 120, 0.35)'})});
const sleep = (ms) => new Promise((done) => setTimeout(done, ms));

export class LiveFit {
  constructor() {
    this.source = new VectorSource();  // the region, drawn over the image
    this.job = null;
    $('fit-cancel').addEventListener('click', () => this.cancel());
  }

  // Fits the seed of `query` (GET /api/fit's parameters) as a job, drawing its region at the map's
  // zoom `maxZoom` as it grows; {seed_rect, fit, summary} once done, an Error otherwise.
  async run(query, maxZoom) {
    this.source.clear();
    const started = await api.post(`/api/fit?${query}`, {});
    this.job = started.id;
    $('fit-cancel').disabled = false;
    let drawn = 0, shown = '';
    try {
      for (;;) {
        const job = await api.get(`/api/jobs/${started.id}`);
        const region = job.partial?.region;
        const key = region && `${region.type} ${region.points} ${region.final}`;
        if (job.pixels && key !== shown) {
          this.draw(job.pixels, maxZoom, region.final);
          shown = key;
          ++drawn;
          if (!region.final) $('fit').textContent = `growing: ${region.type}, ${region.points} points`;
        }
        if (job.state === 'done')
          return {seed_rect: started.seed_rect, fit: job.result, summary: job.summary};
        if (job.state !== 'running') throw new Error(job.error || job.state);
        await sleep(100);
      }
    } finally {
      this.job = null;
      $('fit-cancel').disabled = true;
      document.body.dataset.fitSteps = drawn;
    }
  }

  async cancel() {
    if (this.job !== null) await api.post(`/api/jobs/${this.job}/cancel`, {});
  }

  clear() { this.source.clear(); }

  draw(pixels, maxZoom, final) {
    const scale = 2 ** (maxZoom - pixels.zoom);
    this.source.clear();
    const style = final ? fittedStyle : growingStyle;
    for (const [x0, y0, x1, y1] of pixels.rects) {
      const [a, b, c, d] = [x0 * scale, -y0 * scale, x1 * scale, -y1 * scale];
      const f = new Feature({geometry: new Polygon([[[a, b], [c, b], [c, d], [a, d], [a, b]]])});
      f.setStyle(style);
      this.source.addFeature(f);
    }
    $('map').dataset.regionRects = pixels.rects.length;
  }
}
