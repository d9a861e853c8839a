// The studio in headless Chromium (Debian's /usr/bin/chromium driven by playwright-core; nothing
// is downloaded), as a person uses it, on a simulated pipe rack (pipe_rack.json): open the page,
// check the image against `asbuilt image`, click a pixel and get `asbuilt pick`'s point, drag a
// seed rectangle on each pipe and get `asbuilt fit`'s surface and `model from-fit`'s pipe, make
// the elbow of the two (`model connect`), copy it (`model copy`), undo, fit the floor as a plane
// and click three rim points for a flange (`model from-fit --as flange`) and two ends for a steel
// member (`--as steel`), start smoothing, see its progress and cancel it, and export the STEP
// `asbuilt export-model` writes. Every step is checked against the CLI run on a copy of the
// archive, and leaves a screenshot in OUT. The fits run as jobs whose region the page draws as
// it grows.
//   node browser_test.mjs --asbuilt build/release/bin/asbuilt --out DIR [--chromium PATH]
import {execFileSync, spawn} from 'node:child_process';
import {createHash} from 'node:crypto';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {fileURLToPath} from 'node:url';
import {chromium} from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));
const args = Object.fromEntries(process.argv.slice(2).reduce((pairs, arg, i, all) => {
  if (arg.startsWith('--')) pairs.push([arg.slice(2), all[i + 1]]);
  return pairs;
}, []));
const asbuilt = path.resolve(args.asbuilt);
const out = path.resolve(args.out || 'studio-browser');
const browserPath = args.chromium ||
  ['/usr/lib/chromium/chromium', '/usr/bin/chromium'].find((p) => fs.existsSync(p));
const token = 'browser-test-token-sixteen';

fs.rmSync(out, {recursive: true, force: true});
fs.mkdirSync(out, {recursive: true});
const work = fs.mkdtempSync(path.join(os.tmpdir(), 'asbuilt-studio-browser-'));
let failures = 0;

function check(ok, what, detail = '') {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}${ok ? '' : ': ' + detail}`);
  if (!ok) failures++;
}
function cli(...argv) {
  return execFileSync(asbuilt, argv, {encoding: 'utf8', maxBuffer: 1 << 28});
}
const sha = (bytes) => createHash('sha256').update(bytes).digest('hex');
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);
// The STEP header's time stamp is the one thing two exports of one model differ by.
const withoutStamp = (text) => text.replace(/FILE_NAME\('([^']*)','[^']*'/, "FILE_NAME('$1',''");

// The web-map pixel of zoom `zoom` towards a direction (index/projection.cpp web_map::PixelAt).
function webPixel(azimuthDeg, zenithDeg, zoom) {
  const n = 256 * 2 ** zoom;
  let a = azimuthDeg * Math.PI / 180;
  a = Math.atan2(Math.sin(a), Math.cos(a));
  let x = (Math.PI - a) / (2 * Math.PI) * n;
  if (x >= n) x -= n;
  const latitude = Math.PI / 2 - zenithDeg * Math.PI / 180;
  const m = Math.log(Math.tan(Math.PI / 4 + latitude / 2));
  return [x, (1 - m / Math.PI) / 2 * n];
}

// ---- the archive, and a copy for the CLI ----
const archive = path.join(work, 'rack');
const cliArchive = path.join(work, 'rack-cli');
cli('simulate', '--scene', path.join(here, 'pipe_rack.json'), '--stations', '1', '-o',
    path.join(work, 's.ptx'), '-q');
cli('ingest', archive, path.join(work, 's.ptx'), '-q');
cli('normals', archive, '-q');
cli('mesh', archive, '-q');
fs.cpSync(archive, cliArchive, {recursive: true});
fs.writeFileSync(path.join(work, 'token'), token + '\n');

// ---- the studio ----
const studio = spawn(asbuilt, ['studio', archive, '--listen', '127.0.0.1:0', '--writable',
                               '--token-file', path.join(work, 'token')],
                     {stdio: ['ignore', 'pipe', 'inherit']});
const address = await new Promise((resolve, reject) => {
  let text = '';
  studio.stdout.on('data', (chunk) => {
    text += chunk;
    const m = text.match(/listening on (\S+)/);
    if (m) resolve(m[1]);
  });
  studio.on('exit', (code) => reject(new Error(`studio exited ${code}`)));
  setTimeout(() => reject(new Error('studio said nothing in 30 s')), 30000);
});

const browser = await chromium.launch({executablePath: browserPath, headless: true,
                                       args: ['--no-sandbox', '--disable-gpu',
                                              // WebGL of the 3D view on the CPU (SwiftShader)
                                              '--use-angle=swiftshader',
                                              '--enable-unsafe-swiftshader']});
const started = Date.now();
try {
  const context = await browser.newContext({viewport: {width: 1400, height: 800},
                                            acceptDownloads: true});
  const page = await context.newPage();
  page.on('pageerror', (e) => check(false, 'no error on the page', e.message));
  const idle = () => page.waitForFunction(() => document.body.dataset.busy === '0');
  const shot = (name) => page.screenshot({path: path.join(out, name)});
  // Waits for the element's answer to change from `before`, and the page to settle.
  const answerOf = async (id, before) => {
    await page.waitForFunction(([id, before]) => {
      const json = document.getElementById(id).dataset.json;
      return json && json !== before && document.body.dataset.busy === '0';
    }, [id, before], {timeout: 120000});
    return JSON.parse(await page.$eval('#' + id, (e) => e.dataset.json));
  };
  const datasetOf = (id) => page.$eval('#' + id, (e) => e.dataset.json || '');

  await page.goto(`http://${address}/#token=${token}`);
  await page.waitForFunction(() => document.body.dataset.ready === 'true' &&
                                   Number(document.body.dataset.tilesLoaded || 0) > 0);
  await idle();
  await page.waitForTimeout(300);  // let the tiles paint
  await shot('01-image.png');
  const zoom = await page.evaluate(() => window.studio.maxZoom);
  check(zoom === 3, 'the pyramid of 1440 columns is zoom 3', String(zoom));
  const firstImageMs = Date.now() - started;
  // The image the page shows is served from the same renderer `asbuilt image` runs.
  const png = path.join(work, 'reflectance.png');
  cli('image', archive, '--scan', '0', '-o', png);
  const served = await page.evaluate(async () =>
    Array.from(new Uint8Array(await (await fetch('/api/image?scan=0')).arrayBuffer())));
  check(sha(Buffer.from(served)) === sha(fs.readFileSync(png)), 'the image is asbuilt image\'s');

  // ---- pick: click a pixel on the horizontal pipe ----
  const [sx, sy] = await page.evaluate(([x, y]) => window.studio.screenOf(x, y),
                                       webPixel(110, 90.3, zoom));
  await page.mouse.click(sx, sy);
  const pick = await answerOf('pick', '');
  await shot('02-pick.png');
  const cliPick = JSON.parse(cli('pick', archive, '--scan', '0', '--azimuth',
                                 String(pick.azimuth), '--zenith', String(pick.zenith), '--json'));
  // The CLI is given the direction as printed (17 digits), so its ray may differ in the last bit.
  const nearly = (a, b) => same(a, b) || (Array.isArray(a) && Array.isArray(b) &&
    a.length === b.length && a.every((v, i) => Math.abs(v - b[i]) < 1e-12));
  check(pick.range !== null && nearly(pick.ray, cliPick.ray) &&
        same({...pick, ray: 0}, {...cliPick, ray: 0}), 'the clicked point is asbuilt pick\'s',
        JSON.stringify([pick, cliPick]));

  // ---- fit a seed rectangle on each pipe, make a pipe of each ----
  await page.check('input[name=mode][value=seed]');
  const seeds = [[118, 89.3, 112, 90.7], [72.4, 72, 71.6, 78]];
  const pipes = [];
  for (const [i, [az0, zen0, az1, zen1]] of seeds.entries()) {
    const [ax, ay] = await page.evaluate(([x, y]) => window.studio.screenOf(x, y),
                                         webPixel(az0, zen0, zoom));
    const [bx, by] = await page.evaluate(([x, y]) => window.studio.screenOf(x, y),
                                         webPixel(az1, zen1, zoom));
    const before = await datasetOf('fit');
    await page.mouse.move(ax, ay);
    await page.mouse.down();
    await page.mouse.move((ax + bx) / 2, (ay + by) / 2, {steps: 4});
    await page.mouse.move(bx, by, {steps: 4});
    await page.mouse.up();
    const fit = await answerOf('fit', before);
    await shot(`0${3 + 2 * i}-fit-${i + 1}.png`);
    // The fit ran as a job whose region the page drew as it grew, then the region fitted.
    const drawn = await page.evaluate(() => [Number(document.body.dataset.fitSteps || 0),
                                             Number(document.getElementById('map').dataset.regionRects || 0)]);
    check(drawn[0] >= 1 && drawn[1] > 0, `fit ${i + 1}'s region is drawn as it grows`,
          JSON.stringify(drawn));
    const cliFit = JSON.parse(cli('fit', cliArchive, '--scan', '0', '--seed-rect',
                                  fit.seed_rect.join(','), '--json'));
    check(fit.fit.type === 'cylinder' && same(fit.fit, cliFit),
          `fit ${i + 1} on its seed rectangle is asbuilt fit's`, JSON.stringify([fit, cliFit]));
    const surface = path.join(work, `fit${i}.json`);
    fs.writeFileSync(surface, JSON.stringify(cliFit));
    const editBefore = await datasetOf('edit');
    await page.click('#make-pipe');
    const made = await answerOf('edit', editBefore);
    await shot(`0${4 + 2 * i}-pipe-${i + 1}.png`);
    const cliMade = JSON.parse(cli('model', cliArchive, 'from-fit', '--surface', surface, '--as',
                                   'pipe', '--json'));
    check(same(made.features, cliMade.features), `pipe ${i + 1} is model from-fit's`,
          JSON.stringify([made.features, cliMade.features]));
    pipes.push(made.features[0].id);
  }

  // ---- select the two pipes: the elbow; then copy it, and undo the copy ----
  for (const id of pipes) await page.check(`#features input[data-id="${id}"]`);
  let before = await datasetOf('edit');
  await page.click('#connect');
  const elbow = await answerOf('edit', before);
  await shot('07-elbow.png');
  const cliElbow = JSON.parse(cli('model', cliArchive, 'connect', String(pipes[0]),
                                  String(pipes[1]), '--json'));
  check(same(elbow.features, cliElbow.features) &&
        elbow.features.some((f) => f.type === 'elbow'), 'the elbow is model connect\'s',
        JSON.stringify([elbow.features, cliElbow.features]));
  const elbowId = elbow.features.find((f) => f.type === 'elbow').id;
  for (const id of pipes) await page.uncheck(`#features input[data-id="${id}"]`);
  await page.check(`#features input[data-id="${elbowId}"]`);
  await page.fill('#copy-step', '0,0,1');
  before = await datasetOf('edit');
  await page.click('#copy');
  const copy = await answerOf('edit', before);
  await shot('08-copy.png');
  const cliCopy = JSON.parse(cli('model', cliArchive, 'copy', String(elbowId), '--step', '0,0,1',
                                 '--json'));
  check(same(copy.features, cliCopy.features), 'the copy is model copy\'s',
        JSON.stringify([copy.features, cliCopy.features]));
  before = await datasetOf('edit');
  await page.click('#undo');
  const undone = await answerOf('edit', before);
  await shot('09-undo.png');
  cli('model', cliArchive, 'undo', '-q');
  const model = JSON.parse(cli('model', archive, 'list', '--json'));
  const cliModel = JSON.parse(cli('model', cliArchive, 'list', '--json'));
  check(undone.undone !== undefined && same(model.features, cliModel.features) &&
        model.features.length === 3, 'after undo the model is the CLI\'s: two pipes, an elbow',
        JSON.stringify([model.features.length, cliModel.features.length]));
  const listed = await page.$$eval('#features li', (items) => items.length);
  check(listed === 3, 'the page lists the three features', String(listed));
  const outlines = await page.$eval('#features', (e) => Number(e.dataset.outlines));
  check(outlines > 3, 'the features are drawn over the image', String(outlines));

  // ---- a flange on the floor: a plane fitted on a seed rectangle, three rim points clicked ----
  const toolsStarted = Date.now();
  const drag = async (from, to) => {
    await page.mouse.move(...from);
    await page.mouse.down();
    await page.mouse.move((from[0] + to[0]) / 2, (from[1] + to[1]) / 2, {steps: 4});
    await page.mouse.move(...to, {steps: 4});
    await page.mouse.up();
  };
  const screenOfDirection = (az, zen) =>
    page.evaluate(([x, y]) => window.studio.screenOf(x, y), webPixel(az, zen, zoom));
  await page.selectOption('#fit-type', 'plane');
  await page.check('input[name=mode][value=seed]');
  before = await datasetOf('fit');
  await drag(await screenOfDirection(42, 126), await screenOfDirection(48, 130));
  const floor = await answerOf('fit', before);
  const cliFloor = JSON.parse(cli('fit', cliArchive, '--scan', '0', '--seed-rect',
                                  floor.seed_rect.join(','), '--type', 'plane', '--json'));
  check(floor.fit.type === 'plane' && same(floor.fit, cliFloor),
        'the floor fitted as a plane is asbuilt fit --type plane\'s',
        JSON.stringify([floor, cliFloor]));
  const floorFile = path.join(work, 'floor.json');
  fs.writeFileSync(floorFile, JSON.stringify(cliFloor));
  await page.selectOption('#fit-type', 'auto');
  await page.check('input[name=mode][value=trace]');
  const scan0 = await page.evaluate(async () =>
    (await (await fetch('/api/scans')).json()).scans[0]);
  const directionOf = (p) => {  // azimuth and zenith, degrees, from the scanner
    const d = p.map((v, k) => v - scan0.origin_world[k]);
    const degrees = 180 / Math.PI;
    return [Math.atan2(d[1], d[0]) * degrees, Math.acos(d[2] / Math.hypot(...d)) * degrees];
  };
  // Zoomed in round the flange, as a person would to click its rim (a screen pixel of the whole
  // scan is a third of a degree, a centimetre there).
  await page.evaluate(([a, b]) => window.studio.fit([...a, ...b]),
                      [webPixel(70, 128, zoom), webPixel(20, 146, zoom)]);
  await page.waitForTimeout(300);
  await idle();
  // Three points of the rim of an NPS 8 class 150 flange (342.9 mm) lying on the floor at (1, 1).
  for (const [i, p] of [[1.17145, 1, 0], [1, 1.17145, 0], [0.82855, 1, 0]].entries()) {
    await page.mouse.click(...await screenOfDirection(...directionOf(p)));
    await page.waitForFunction((n) =>
      JSON.parse(document.getElementById('trace').dataset.json || '[]').length === n &&
      document.body.dataset.busy === '0', i + 1);
  }
  const rim = JSON.parse(await page.$eval('#trace', (e) => e.dataset.json));
  await shot('09a-flange-rim.png');
  before = await datasetOf('edit');
  await page.click('#make-flange');
  const flange = await answerOf('edit', before);
  await shot('09b-flange.png');
  const cliFlange = JSON.parse(cli('model', cliArchive, 'from-fit', '--surface', floorFile, '--as',
                                   'flange', ...rim.flatMap((p) => ['--rim', p.join(',')]),
                                   '--json'));
  check(same(flange.features, cliFlange.features) && flange.features[0]?.type === 'flange',
        'the flange of the plane and three rim points is model from-fit --as flange\'s',
        JSON.stringify([flange.features, cliFlange.features]));
  // A steel member on the floor by hand: its two ends clicked on the plane, a catalogue section.
  const steelStarted = Date.now();
  for (const [i, p] of [[0.7, 1.5, 0], [1.5, 0.7, 0]].entries()) {
    await page.mouse.click(...await screenOfDirection(...directionOf(p)));
    await page.waitForFunction((n) =>
      JSON.parse(document.getElementById('trace').dataset.json || '[]').length === n &&
      document.body.dataset.busy === '0', i + 1);
  }
  const ends = JSON.parse(await page.$eval('#trace', (e) => e.dataset.json));
  await page.fill('#steel-section', 'H 200x200x8x12');
  before = await datasetOf('edit');
  await page.click('#make-steel');
  const steel = await answerOf('edit', before);
  await shot('09b2-steel.png');
  await page.evaluate((e) => window.studio.fit(e), scan0.pyramid.extent);  // the whole scan again
  const cliSteel = JSON.parse(cli('model', cliArchive, 'from-fit', '--surface', floorFile, '--as',
                                  'steel', ...ends.flatMap((p) => ['--trace', p.join(',')]),
                                  '--section', 'H 200x200x8x12', '--json'));
  check(same(steel.features, cliSteel.features) && steel.features[0]?.type === 'steel',
        'the steel member of the plane and two ends is model from-fit --as steel\'s',
        JSON.stringify([steel.features, cliSteel.features]));
  const steelMs = Date.now() - steelStarted;

  // ---- a long job: smoothing started from the page, its progress shown, then cancelled ----
  await page.selectOption('#job-name', 'smooth');
  await page.fill('#job-params', 'iterations=3');
  await page.click('#job-start');
  await page.waitForFunction(() => {
    const job = JSON.parse(document.getElementById('job').dataset.json || 'null');
    return job?.state === 'running' && job.progress?.done > 0;
  }, null, {timeout: 60000});
  const progressShown = await page.$eval('#job-progress', (e) => e.value);
  await shot('09c-job-progress.png');
  await page.click('#job-cancel');
  await page.waitForFunction(() => document.getElementById('job').dataset.state !== 'running',
                             null, {timeout: 60000});
  const job = JSON.parse(await page.$eval('#job', (e) => e.dataset.json));
  await idle();
  await shot('09d-job-cancelled.png');
  check(progressShown > 0 && progressShown < 1 && job.state === 'cancelled' &&
        job.progress.done < job.progress.total,
        'smoothing started from the page showed its progress and stopped when cancelled',
        JSON.stringify([progressShown, job]));
  const toolsMs = Date.now() - toolsStarted;

  // ---- the perspective view of a region round the elbow: `asbuilt view`'s bytes ----
  await page.check('input[name=mode][value=region]');
  const corners = [];
  for (const [az, zen] of [[122, 66], [64, 96]])
    corners.push(await page.evaluate(([x, y]) => window.studio.screenOf(x, y),
                                     webPixel(az, zen, zoom)));
  await page.mouse.move(...corners[0]);
  await page.mouse.down();
  await page.mouse.move((corners[0][0] + corners[1][0]) / 2, (corners[0][1] + corners[1][1]) / 2,
                        {steps: 4});
  await page.mouse.move(...corners[1], {steps: 4});
  await page.mouse.up();
  await page.waitForFunction(() => Number(document.getElementById('view-img').dataset.loaded) > 0 &&
                                   document.body.dataset.busy === '0');
  await shot('10-perspective.png');
  const viewUrl = await page.$eval('#view-img', (e) => e.dataset.url);
  const q = new URL(viewUrl, 'http://x').searchParams;
  const servedView = await page.evaluate(async (url) =>
    Array.from(new Uint8Array(await (await fetch(url)).arrayBuffer())), viewUrl);
  const viewPng = path.join(work, 'view.png');
  cli('view', archive, '--scan', '0', '--yaw', q.get('yaw'), '--pitch', q.get('pitch'), '--fov',
      q.get('fov'), '--size', q.get('size'), '--stretch-tiles', '256', '--model', '-o', viewPng,
      '-q');
  // The camera looks at the region's middle (azimuth 93°, latitude 9°).
  check(Math.abs(Number(q.get('yaw')) - 93) < 1 && Math.abs(Number(q.get('pitch')) - 9) < 1,
        'the perspective view looks at the region dragged', viewUrl);
  check(q.get('model') === '1' && sha(Buffer.from(servedView)) === sha(fs.readFileSync(viewPng)),
        'the perspective view of the region is asbuilt view --model\'s', viewUrl);

  // ---- the 3D view: the points streamed by level of detail, the model's outlines among them ----
  await page.click('#tabs button[data-panel=cloud]');
  await page.waitForFunction(() => {
    const c = document.getElementById('cloud-canvas');
    return Number(c.dataset.settled) > 0 && document.body.dataset.busy === '0';
  }, null, {timeout: 60000});
  const cloud = await page.$eval('#cloud-canvas', (c) => ({...c.dataset}));
  await shot('11-cloud.png');
  const scanPoints = await page.evaluate(async () =>
    (await (await fetch('/api/scans')).json()).scans[0].points);
  check(Number(cloud.points) > 0 && Number(cloud.points) <= scanPoints &&
        /[12]/.test(cloud.levels) && Number(cloud.lines) > 3,
        'the 3D view streamed points, finer near the camera, and drew the model',
        JSON.stringify(cloud));

  // ---- the mesh in the 3D view, and the spherical and world views (seed 000 Fig 3) ----
  const viewsStarted = Date.now();
  // The 3D view's dataset once view `view` has settled with a positive `count`.
  const settledView = (view, count) => page.waitForFunction(([view, count]) => {
    const d = document.getElementById('cloud-canvas').dataset;
    return document.body.dataset.busy === '0' && Number(d.settled) > 0 && d.view === view &&
           Number(d[count]) > 0;
  }, [view, count], {timeout: 60000}).then(() => page.$eval('#cloud-canvas', (c) => ({...c.dataset})));
  await page.check('#cloud-mesh');
  const mesh = await settledView('scan', 'meshTriangles');
  const lap = [Date.now() - viewsStarted];
  await shot('11b-mesh.png');
  const blockAnswer = await page.evaluate(async () => {
    const r = await fetch('/api/mesh?scan=0&rect=640,256,769,385');
    const v = new DataView(await r.arrayBuffer());
    return [v.getUint32(4, true), v.getUint32(8, true)];
  });
  const off = path.join(work, 'block.off');
  cli('export-mesh', archive, '--scan', '0', '--rect', '640,256,769,385', '--frame', 'world', '-o',
      off, '-q');
  const [, offVertices, offFaces] = fs.readFileSync(off, 'utf8').match(/\n(\d+) (\d+) 0\n/);
  check(Number(mesh.meshTriangles) > 1000 && Number(mesh.meshBlocks) >= 4 &&
        same(blockAnswer, [Number(offVertices), Number(offFaces)]),
        'the 3D view streamed the mesh by blocks, each asbuilt export-mesh --rect\'s',
        JSON.stringify({mesh, blockAnswer, offVertices, offFaces}));
  await page.selectOption('#cloud-mode', 'spherical');
  const sphere = await settledView('spherical', 'sphereTiles');
  lap.push(Date.now() - viewsStarted);
  await shot('11c-spherical.png');
  check(Number(sphere.sphereTiles) > 0 && Number(sphere.lines) === Number(cloud.lines),
        'the spherical view put the image on a sphere round the scanner, the model in it',
        JSON.stringify(sphere));
  await page.selectOption('#cloud-mode', 'world');
  const world = await settledView('world', 'worldScans');
  lap.push(Date.now() - viewsStarted);
  await shot('11d-world.png');
  check(Number(world.worldScans) === 1 && Number(world.points) > 0 &&
        Number(world.lines) === Number(cloud.lines),
        'the world view drew every scan\'s points and the model in the world frame',
        JSON.stringify(world));
  console.log(`mesh, spherical and world views: ${Date.now() - viewsStarted} ms ` +
              `(mesh shown, checked, spherical shown, world shown at ${lap.join(', ')} ms)`);
  await page.click('#tabs button[data-panel=map]');

  // ---- the README's picture: the pipe rack being modelled ----
  await page.setViewportSize({width: 1100, height: 600});
  await page.evaluate(([a, b]) => window.studio.fit([...a, ...b]),
                      [webPixel(135, 70, zoom), webPixel(50, 100, zoom)]);
  await page.waitForTimeout(300);
  await idle();
  await shot('studio.png');
  await page.setViewportSize({width: 1400, height: 800});

  // ---- export STEP ----
  const download = page.waitForEvent('download');
  await page.click('#export');
  const step = path.join(out, 'model.step');
  await (await download).saveAs(step);
  await shot('12-export.png');
  const cliStep = path.join(work, 'cli.step');
  cli('export-model', archive, '-o', cliStep, '-q');
  check(withoutStamp(fs.readFileSync(step, 'utf8')) === withoutStamp(fs.readFileSync(cliStep, 'utf8')),
        'the STEP export is asbuilt export-model\'s (to its time stamp)');
  console.log(`first image ${firstImageMs} ms after the browser started; ` +
              `session ${Date.now() - started} ms (the flange, the steel member and the ` +
              `cancelled job ${toolsMs} ms, of which the steel member ${steelMs} ms)`);
} catch (e) {
  check(false, 'the session ran to its end', e.stack || String(e));
} finally {
  await browser.close();
  studio.kill('SIGTERM');
  fs.rmSync(work, {recursive: true, force: true});
}
console.log(failures ? `${failures} check(s) failed; screenshots in ${out}` : `all checks passed; screenshots in ${out}`);
process.exit(failures ? 1 : 0);
