// The studio as the browser sees it (issue 23): time to first image (navigation → the first tile
// painted, and → every tile of the first view), and the latency of pick, view and fit calls made
// by the page (fetch in headless Chromium, p50/p95), against the baseline of the same call made by
// the CLI (one `asbuilt pick|view|fit` process each: what a page without the studio would wait).
//   node bench/studio_bench.mjs --asbuilt build/release/bin/asbuilt --archive A [--scan 0]
//        [--rounds 50] [--cli-rounds 10] [--fit az0,zen0,az1,zen1] [--web-dir D] [--json OUT]
// (--web-dir: the bundled page to serve, e.g. another commit's, to compare the page's start.)
import {execFileSync, spawn} from 'node:child_process';
import fs from 'node:fs';
import {createRequire} from 'node:module';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const {chromium} = createRequire(path.join(here, '../tools/studio/web/package.json'))(
  'playwright-core');
const args = Object.fromEntries(process.argv.slice(2).reduce((pairs, arg, i, all) => {
  if (arg.startsWith('--')) pairs.push([arg.slice(2), all[i + 1]]);
  return pairs;
}, []));
const asbuilt = path.resolve(args.asbuilt);
const archive = path.resolve(args.archive);
const scan = args.scan || '0';
const rounds = Number(args.rounds || 50);
const cliRounds = Number(args['cli-rounds'] || Math.min(rounds, 10));
const browserPath = ['/usr/lib/chromium/chromium', '/usr/bin/chromium'].find((p) => fs.existsSync(p));

const quantile = (values, q) => {
  const s = [...values].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))];
};
const summary = (values) => ({p50_ms: +quantile(values, 0.5).toFixed(2),
                              p95_ms: +quantile(values, 0.95).toFixed(2), n: values.length});
function cliMs(argv) {
  const t = process.hrtime.bigint();
  try {
    execFileSync(asbuilt, argv, {stdio: 'ignore'});
  } catch (e) {
    if (e.status !== 2) throw e;  // a pick that finds no return is still timed
  }
  return Number(process.hrtime.bigint() - t) / 1e6;
}
// A deterministic sequence of numbers in [0, 1) (a linear congruential generator).
let seed = 12345;
const random = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);

const webDir = args['web-dir'] ? ['--web-dir', path.resolve(args['web-dir'])] : [];
const studio = spawn(asbuilt, ['studio', archive, '--listen', '127.0.0.1:0', ...webDir],
                     {stdio: ['ignore', 'pipe', 'inherit']});
const address = await new Promise((resolve, reject) => {
  let text = '';
  studio.stdout.on('data', (c) => {
    text += c;
    const m = text.match(/listening on (\S+)/);
    if (m) resolve(m[1]);
  });
  studio.on('exit', (code) => reject(new Error(`studio exited ${code}`)));
});
const browser = await chromium.launch({executablePath: browserPath, headless: true,
                                       args: ['--no-sandbox', '--disable-gpu']});
const report = {archive, scan, rounds, machine: {cpus: (await import('node:os')).cpus().length}};
try {
  const page = await (await browser.newContext({viewport: {width: 1400, height: 800}})).newPage();
  await page.goto(`http://${address}/`);
  await page.waitForFunction(() => Number(document.body.dataset.tilesLoaded || 0) > 0,
                             null, {timeout: 600000});
  const first = await page.evaluate(() => performance.now());
  await page.waitForFunction(() => document.body.dataset.busy === '0', null, {timeout: 600000});
  await page.waitForLoadState('networkidle', {timeout: 600000});
  const entries = await page.evaluate(() => performance.getEntriesByType('resource')
    .filter((e) => e.name.includes('/api/tiles/'))
    .map((e) => ({start: e.startTime, end: e.responseEnd})));
  const tiles = entries.map((e) => e.end);
  // When the page first asked for a tile: what comes before is the page itself (its bundle
  // fetched and run, the scan list), after it the studio's tiles.
  const asked = Math.min(...entries.map((e) => e.start));
  report.first_image = {first_tile_ms: +first.toFixed(1),
                        all_tiles_ms: +Math.max(...tiles).toFixed(1), tiles: tiles.length,
                        first_tile_asked_ms: +asked.toFixed(1),
                        tile_ms: summary(entries.map((e) => e.end - e.start))};
  const info = await page.evaluate(() => fetch('/api/scans').then((r) => r.json()));
  const s = info.scans.find((x) => String(x.id) === scan);
  const [x0, y0, x1, y1] = s.pyramid.extent;
  const zoom = s.pyramid.max_zoom;
  // Each call timed in the page: fetch to the last byte.
  const timed = (urls) => page.evaluate(async (urls) => {
    const out = [];
    for (const url of urls) {
      const t = performance.now();
      const r = await fetch(url);
      await r.arrayBuffer();
      if (!r.ok && r.status !== 404) throw new Error(`${url}: ${r.status}`);
      out.push(performance.now() - t);
    }
    return out;
  }, urls);
  const picks = [], views = [];
  for (let i = 0; i < rounds; ++i) {
    picks.push(`/api/pick?scan=${scan}&zoom=${zoom}&x=${x0 + random() * (x1 - x0)}` +
               `&y=${y0 + random() * (y1 - y0)}`);
    views.push(`/api/view?scan=${scan}&yaw=${Math.round(random() * 360)}&pitch=` +
               `${Math.round(random() * 40 - 20)}&fov=60&size=800x600`);
  }
  report.pick = summary(await timed(picks));
  report.view = summary(await timed(views));
  // The same views again, as a person turning back to where they looked: what the studio kept
  // of the first (its decoded cells) answers them.
  report.view_again = summary(await timed(views));
  const cliPick = [], cliView = [];
  for (let i = 0; i < cliRounds; ++i) {
    cliPick.push(cliMs(['pick', archive, '--scan', scan, '--azimuth', String(random() * 360),
                        '--zenith', '110', '--json']));
    cliView.push(cliMs(['view', archive, '--scan', scan, '--yaw', String(random() * 360),
                        '--pitch', '0', '--fov', '60', '--size', '800x600', '-o', '/dev/null']));
  }
  report.pick.cli_baseline = summary(cliPick);
  report.view.cli_baseline = summary(cliView);
  if (args.fit) {
    const [az0, zen0, az1, zen1] = args.fit.split(',').map(Number);
    const fits = [];
    for (let i = 0; i < Math.max(3, Math.round(rounds / 5)); ++i)
      fits.push(`/api/fit?scan=${scan}&seed_direction=${(az0 + az1) / 2},${(zen0 + zen1) / 2}`);
    report.fit = summary(await timed(fits));
    report.fit.cli_baseline = summary([0, 1, 2].map(() => cliMs(
      ['fit', archive, '--scan', scan, '--seed-direction', `${(az0 + az1) / 2},${(zen0 + zen1) / 2}`,
       '--json'])));
  }
} finally {
  await browser.close();
  studio.kill('SIGTERM');
}
console.log(JSON.stringify(report, null, 2));
if (args.json) fs.writeFileSync(args.json, JSON.stringify(report, null, 2));
