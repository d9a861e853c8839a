// Long jobs from the page: detect, automatic modelling, smoothing (any job of `GET /api/jobs`'s
// "available": the job and visitor tables the CLI runs), started by `POST /api/jobs`, their
// progress polled from `GET /api/jobs/ID` (the scan being worked, the share done), cancelled by
// `POST /api/jobs/ID/cancel`. When a job that writes has ended the page reloads what it shows
// (the scan's kinds, its tiles, the model).
import {api, hasToken} from './api.js';

const $ = (id) => document.getElementById(id);
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// "iterations=3 window=5" → {iterations: "3", window: "5"}; the server checks each.
function parameters(text) {
  const out = {};
  for (const pair of text.split(/[\s,]+/).filter(Boolean)) {
    const at = pair.indexOf('=');
    if (at <= 0) throw new Error(`parameter '${pair}' is not name=value`);
    out[pair.slice(0, at)] = pair.slice(at + 1);
  }
  return out;
}

export class Jobs {
  // ctx: {status(text, error), scans() → the scan list, written(job) → reloads after a write}.
  constructor(ctx) {
    this.ctx = ctx;
    this.current = null;  // the id of the job shown
    $('job-start').addEventListener('click', () => this.start());
    $('job-cancel').addEventListener('click', () => this.cancel());
  }

  async load() {
    const listing = await api.get('/api/jobs');
    const first = ['detect', 'model_auto', 'smooth'];
    const names = listing.available.map((a) => a.name)
      .sort((a, b) => (first.indexOf(a) + 1 || 99) - (first.indexOf(b) + 1 || 99));
    const described = Object.fromEntries(listing.available.map((a) => [a.name, a]));
    $('job-name').replaceChildren(...names.map((n) => {
      const option = new Option(n, n);
      const {description, parameters: names} = described[n];
      option.title = `${description} (parameters: ${names.join(', ')})`;
      return option;
    }));
    const scans = this.ctx.scans().map((s) => new Option(`${s.id} ${s.name}`, s.id));
    $('job-scan').replaceChildren(new Option('every scan', ''), ...scans);
    $('job-start').disabled = !hasToken();
  }

  async start() {
    let body;
    try {
      body = {job: $('job-name').value, parameters: parameters($('job-params').value)};
    } catch (e) { this.ctx.status(e.message, true); return; }
    if ($('job-scan').value !== '') body.scan = $('job-scan').value;
    let job;
    try { job = await api.post('/api/jobs', body); } catch (e) {
      this.ctx.status(`${body.job}: ${e.message}`, true);
      return;
    }
    this.current = job.id;
    await this.follow(job);
  }

  // Shows the job and polls it until it ends.
  async follow(job) {
    this.show(job);
    while (job.state === 'running') {
      await sleep(250);
      try { job = await api.get(`/api/jobs/${job.id}`); } catch (e) {
        this.ctx.status(`job ${job.id}: ${e.message}`, true);
        return;
      }
      if (this.current === job.id) this.show(job);
    }
    if (job.writes) await this.ctx.written(job);
  }

  async cancel() {
    if (this.current === null) return;
    try { this.show(await api.post(`/api/jobs/${this.current}/cancel`, {})); } catch (e) {
      this.ctx.status(`cancel: ${e.message}`, true);
    }
  }

  show(job) {
    const p = job.progress;
    const fraction = job.state === 'done' ? 1 : (p?.fraction ?? 0);
    $('job-progress').value = fraction;
    let text = `${job.job} #${job.id}: ${job.state}, ${Math.round(fraction * 100)} %, ` +
               `${job.seconds.toFixed(1)} s`;
    if (p) text += `\nscan ${p.scan_name} (${p.index + 1} of ${p.scans}): ${p.done} of ${p.total}`;
    if (job.summary) text += '\n' + job.summary.trim();
    if (job.error) text += '\n' + job.error;
    $('job').textContent = text;
    $('job').dataset.json = JSON.stringify(job);
    $('job').dataset.state = job.state;
    $('job-cancel').disabled = job.state !== 'running' || !hasToken();
    this.ctx.status(`${job.job}: ${job.state}`, job.state === 'failed');
  }
}
