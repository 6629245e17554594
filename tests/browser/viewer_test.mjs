// The viewer (viewer/) in headless Chromium, against the bake it shows:
//   node tests/browser/viewer_test.mjs RADIOSITY SOURCE_DIR SCRATCH_DIR
// For the Cornell box and the classroom: bakes, runs `radiosity view`, loads the page and fails
// on any console error, page error or failed request; then
//   1. the canvas at the preview's camera, size and exposure against preview.png (the bake's own
//      ray-cast render): mean absolute difference of the sRGB values, and the share of pixels
//      with a channel off by more than 24 of 255, each under a bound (BOUNDS below);
//   2. the exposure slider at +1 stop doubles the linear value of mid-tone pixels;
//   3. false colour: pixels' colours read back through the legend's own colours and scale give
//      the lux of the lightmap texels under them (the EXR page read here, sampled at the pixel's
//      TEXCOORD_1 in glTF's convention: an upside-down lightmap fails), and, looser, the lux that
//      `radiosity illuminance` computes afresh at the surface point under them.
// Once, the same page from a job server (GET /v1/jobs/{id}/view, bearer token in the fragment)
// against that job's preview.png. And once, a bake with light groups (the Cornell box's light as
// the one group "ceiling"): one slider per group; at weight 1 the canvas against preview.png (the
// all-on bake) as in 1., at 0.5 mid-tone pixels' linear value halves, false colour reads back
// half the group's texels as in 3., at 0 the lit pixels go black, and back at 1 the first frame
// again, all without reloading the page. Screenshots are left in SCRATCH_DIR.
import { spawn, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import readline from 'node:readline';
import { pathToFileURL } from 'node:url';

const [radiosity, sourceDir, scratch] = process.argv.slice(2).map((p) => path.resolve(p));
const tools = createRequire(path.join(sourceDir, 'tests/tools/package.json'));
const puppeteer = tools('puppeteer-core');
const { PNG } = tools('pngjs');
const three = await import(pathToFileURL(path.join(sourceDir, 'viewer/node_modules/three/build/three.module.js')).href);
const { EXRLoader } = await import(pathToFileURL(path.join(sourceDir, 'viewer/node_modules/three/examples/jsm/loaders/EXRLoader.js')).href);

// Measured with tools/package-lock.json's puppeteer-core and Debian's chromium 156 (SwiftShader):
// see docs/validation.md, "The viewer".
const BOUNDS = {
  cornell_box: { mad: 3.0, offShare: 0.02 },
  classroom: { mad: 3.0, offShare: 0.02 },
};
const OFF_BY = 24;           // "off": a channel differs by more than this (of 255)
const TEXEL_MEDIAN = 0.02;   // |log(lux_view / lux_texel)|, median over the sampled pixels
const TEXEL_P90 = 0.05;      // and its 90th percentile
const QUERY_MEDIAN = 0.1;    // |log(lux_view / lux_query)|, median (Haar's flat elements against a point's fresh gather)
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
const BLACK = 2;             // of 255: a pixel "black" at a group weight of 0 has no channel above this

const scenes = [
  { name: 'cornell_box', file: 'tests/data/scenes/cornell_box.gltf', args: [] },
  // The default (1 %) classroom bake takes minutes on 2 cores; 5 % keeps the test short and the
  // comparison is the same: the viewer against the preview of the same bake.
  { name: 'classroom', file: 'tests/data/scenes/classroom.glb', args: ['--residual', '0.05'] },
];

function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exitCode = 1;
}

function run(args, options = {}) {
  const t0 = Date.now();
  const result = spawnSync(radiosity, args, { encoding: 'utf8', maxBuffer: 64 << 20, ...options });
  if (result.status !== 0) throw new Error(`radiosity ${args.join(' ')} exited ${result.status}: ${result.stderr.slice(-2000)}`);
  return { stdout: result.stdout, seconds: (Date.now() - t0) / 1000 };
}

// As run, without blocking the event loop: a server started here writes its log into pipes that
// only the event loop drains, and a blocked loop stalls the server's threads on a full pipe.
function runBeside(args) {
  const t0 = Date.now();
  const child = spawn(radiosity, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let stdout = '';
  let stderr = '';
  child.stdout.on('data', (d) => { stdout += d; });
  child.stderr.on('data', (d) => { stderr = (stderr + d).slice(-4000); });
  return new Promise((resolve, reject) => {
    child.once('error', reject);
    child.once('close', (code) => {
      if (code !== 0) reject(new Error(`radiosity ${args.join(' ')} exited ${code}: ${stderr.slice(-2000)}`));
      else resolve({ stdout, seconds: (Date.now() - t0) / 1000 });
    });
  });
}

// Starts a radiosity server command; resolves with its process and the URL its first line names.
function startServer(args) {
  const child = spawn(radiosity, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  child.stderr.on('data', (d) => { stderr = (stderr + d).slice(-4000); });
  return new Promise((resolve, reject) => {
    const lines = readline.createInterface({ input: child.stdout });
    lines.once('line', (line) => {
      const url = line.match(/http:\/\/\S+/)?.[0];
      url ? resolve({ child, url: url.replace(/\/$/, '') }) : reject(new Error(`unexpected first line: ${line}`));
    });
    child.once('exit', (code) => reject(new Error(`radiosity ${args[0]} exited ${code}: ${stderr}`)));
  });
}

function stop(server) {
  server.child.kill('SIGTERM');
}

const decode = (buffer) => PNG.sync.read(buffer);
const toLinear = (c) => { const s = c / 255; return s <= 0.04045 ? s / 12.92 : Math.pow((s + 0.055) / 1.055, 2.4); };

// Mean absolute difference of the sRGB values (0–255) and the share of pixels with a channel off
// by more than OFF_BY.
function compareImages(a, b) {
  if (a.width !== b.width || a.height !== b.height) throw new Error(`sizes differ: ${a.width}×${a.height} against ${b.width}×${b.height}`);
  let sum = 0, off = 0;
  const n = a.width * a.height;
  for (let i = 0; i < n; ++i) {
    let worst = 0;
    for (let c = 0; c < 3; ++c) {
      const d = Math.abs(a.data[4 * i + c] - b.data[4 * i + c]);
      sum += d;
      worst = Math.max(worst, d);
    }
    off += worst > OFF_BY;
  }
  return { mad: sum / (3 * n), offShare: off / n };
}

async function openPage(browser, url, problems) {
  const page = await browser.newPage();
  page.on('console', (m) => m.type() === 'error' && problems.push(`console error: ${m.text()}`));
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => r.status() >= 400 && problems.push(`HTTP ${r.status()}: ${r.url()}`));
  await page.setViewport({ width: 1100, height: 800, deviceScaleFactor: 1 });
  await page.goto(url);
  await page.waitForSelector('body[data-state]', { timeout: 180000 });
  const state = await page.evaluate(() => document.body.dataset.state);
  if (state !== 'ready') throw new Error(`the page did not load: ${await page.$eval('#status', (e) => e.textContent)}`);
  return page;
}

// The canvas after the next frame, as decoded PNG.
async function canvasShot(page, file) {
  const buffer = await (await page.$('#view')).screenshot({ path: file });
  return decode(Buffer.from(buffer));
}

async function frame(page, action) {
  const before = await page.evaluate(() => Number(document.body.dataset.frames));
  await page.evaluate(action);
  await page.waitForFunction((n) => Number(document.body.dataset.frames) > n, {}, before);
}

async function checkPreview(page, previewFile, name, bound) {
  const shot = await canvasShot(page, path.join(scratch, `${name}_viewer.png`));
  const preview = decode(fs.readFileSync(previewFile));
  const d = compareImages(shot, preview);
  console.log(`${name}: viewer against preview.png (${shot.width}×${shot.height}): mean |ΔsRGB| ${d.mad.toFixed(3)}, ` +
              `pixels off by > ${OFF_BY}: ${(100 * d.offShare).toFixed(3)} %`);
  if (!(d.mad <= bound.mad)) fail(`${name}: mean |ΔsRGB| ${d.mad.toFixed(3)} > ${bound.mad}`);
  if (!(d.offShare <= bound.offShare)) fail(`${name}: ${(100 * d.offShare).toFixed(3)} % of the pixels off, > ${100 * bound.offShare} %`);
  return shot;
}

// A range input moved to `value`, as a drag would (an input event), after the next frame.
async function setSlider(page, id, value) {
  await frame(page, `(() => {
    const slider = document.getElementById(${JSON.stringify(id)});
    slider.value = ${JSON.stringify(String(value))};
    slider.dispatchEvent(new Event('input'));
  })()`);
}

// The mid-tone pixels of `base` (green between 2 % and 40 % linear: none clipped after doubling,
// none lost in 8 bits after halving): the median of their linear value in `other` over `base`.
function midToneRatio(base, other) {
  const ratios = [];
  for (let i = 0; i < base.width * base.height; ++i) {
    const y0 = toLinear(base.data[4 * i + 1]), y1 = toLinear(other.data[4 * i + 1]);
    if (y0 > 0.02 && y0 < 0.4) ratios.push(y1 / y0);
  }
  ratios.sort((a, b) => a - b);
  return { median: ratios[Math.floor(ratios.length / 2)], count: ratios.length };
}

// +1 stop: the mid-tone pixels double.
async function checkExposure(page, name, base) {
  await setSlider(page, 'exposure', 1);
  const brighter = await canvasShot(page, path.join(scratch, `${name}_plus1.png`));
  const { median, count } = midToneRatio(base, brighter);
  console.log(`${name}: exposure +1 stop: median linear ratio ${median?.toFixed(4)} over ${count} mid-tone pixels`);
  if (!(count > 1000 && Math.abs(median - 2) < 0.05)) fail(`${name}: +1 stop gave a median ratio ${median} (want 2 ± 0.05)`);
  await frame(page, () => document.getElementById('reset').click());
}

// The legend's colours and scale as the page drew them: lux for a colour, by the nearest column.
async function readLegend(page) {
  return page.evaluate(() => {
    const legend = document.getElementById('legend');
    const pixels = legend.getContext('2d').getImageData(0, legend.height >> 1, legend.width, 1).data;
    return { colours: Array.from(pixels), width: legend.width, ...legend.dataset };
  });
}

function luxOfColour(legend, rgb) {
  let best = 0, bestDistance = Infinity;
  for (let x = 0; x < legend.width; ++x) {
    const d = [0, 1, 2].reduce((s, c) => s + (legend.colours[4 * x + c] - rgb[c]) ** 2, 0);
    if (d < bestDistance) [best, bestDistance] = [x, d];
  }
  const t = best / (legend.width - 1), min = Number(legend.min), max = Number(legend.max);
  return { lux: legend.scale === 'log' ? min * Math.pow(max / min, t) : min + t * (max - min), t, distance: Math.sqrt(bestDistance) };
}

// The luminance of page `p` in the folder `lightmaps` (a bake's lightmaps/, or a light group's
// lightmaps/NAME/) at TEXCOORD_1 (u, v), bilinear between texel centres. glTF puts v = 0 at the
// image's first row; EXRLoader returns the rows last first.
const pages = new Map();
function texelLux(lightmaps, p, [u, v]) {
  const file = path.join(lightmaps, `page_${String(p).padStart(3, '0')}.exr`);
  if (!pages.has(file)) {
    const buffer = fs.readFileSync(file);
    pages.set(file, new EXRLoader().setDataType(three.FloatType).parse(buffer.buffer.slice(buffer.byteOffset, buffer.byteOffset + buffer.length)));
  }
  const { data, width, height } = pages.get(file);
  const at = (x, row) => {
    const i = 4 * ((height - 1 - Math.min(height - 1, Math.max(0, row))) * width + Math.min(width - 1, Math.max(0, x)));
    return 0.2126 * data[i] + 0.7152 * data[i + 1] + 0.0722 * data[i + 2];
  };
  const x = u * width - 0.5, y = v * height - 0.5, x0 = Math.floor(x), y0 = Math.floor(y), fx = x - x0, fy = y - y0;
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) + fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

const percentile = (sorted, q) => sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
const logErrors = (pairs) => pairs.map(([a, b]) => Math.abs(Math.log(a / b))).sort((a, b) => a - b);

// False colour against the lux `texel(hit)` says (the bake's lightmap texels unless told) and,
// with `query`, against `radiosity illuminance` at the same points.
async function checkFalseColour(page, dir, name, { texel: texelOf = (hit) => texelLux(path.join(dir, 'lightmaps'), hit.page, hit.uv1), query: withQuery = true } = {}) {
  await frame(page, () => document.querySelector('input[name=mode][value=lux]').click());
  const legend = await readLegend(page);
  const shot = await canvasShot(page, path.join(scratch, `${name}_lux.png`));
  // A grid of pixels; those on a surface, off the scale's ends and not on an edge are compared.
  const samples = [];
  for (let gy = 1; gy < 12; ++gy)
    for (let gx = 1; gx < 12; ++gx) {
      const x = Math.floor((gx * shot.width) / 12), y = Math.floor((gy * shot.height) / 12);
      const hit = await page.evaluate((px, py) => window.radiosityViewer.pick(px, py), x, y);
      if (!hit || hit.page === null) continue;
      const i = 4 * (y * shot.width + x);
      const read = luxOfColour(legend, [shot.data[i], shot.data[i + 1], shot.data[i + 2]]);
      if (read.distance < 6 && read.t > 0.01 && read.t < 0.99) samples.push({ ...hit, view: read.lux, texel: texelOf(hit) });
    }
  const texel = logErrors(samples.map((s) => [s.view, s.texel]));
  let query = null;
  if (withQuery) {
    const csv = path.join(scratch, `${name}_points.csv`);
    // The point moved 1 mm off the surface, along its normal, so that it is not inside it.
    fs.writeFileSync(csv, 'x,y,z,nx,ny,nz\n' + samples.map((s) =>
      [...s.point.map((p, k) => p + 1e-3 * s.normal[k]), ...s.normal].join(',')).join('\n') + '\n');
    const rows = run(['illuminance', dir, '--points', csv]).stdout.trim().split('\n').slice(1);
    query = logErrors(rows.map((row, k) => [samples[k].view, Number(row.split(',')[6])]));
  }
  console.log(`${name}: false colour (${legend.scale}, ${Number(legend.min).toPrecision(3)}–${Number(legend.max).toPrecision(3)} lx) at ${samples.length} pixels, ` +
              `|log(lux read back / lux)|: against the texels median ${percentile(texel, 0.5)?.toFixed(4)}, 90th percentile ${percentile(texel, 0.9)?.toFixed(4)}` +
              (query ? `; against radiosity illuminance median ${percentile(query, 0.5)?.toFixed(4)}, 90th percentile ${percentile(query, 0.9)?.toFixed(4)}` : ''));
  if (!(samples.length >= 20)) fail(`${name}: only ${samples.length} false-colour pixels could be compared`);
  if (!(percentile(texel, 0.5) <= TEXEL_MEDIAN && percentile(texel, 0.9) <= TEXEL_P90))
    fail(`${name}: false colour against the lightmap texels: median ${percentile(texel, 0.5)}, 90th percentile ${percentile(texel, 0.9)} (bounds ${TEXEL_MEDIAN}, ${TEXEL_P90})`);
  if (query && !(percentile(query, 0.5) <= QUERY_MEDIAN))
    fail(`${name}: false colour against radiosity illuminance: median ${percentile(query, 0.5)} (bound ${QUERY_MEDIAN})`);
  await page.screenshot({ path: path.join(scratch, `${name}_lux_page.png`) });
  await frame(page, () => document.querySelector('input[name=mode][value=lit]').click());
}

// The JSON chunk of a .glb.
function glbJson(file) {
  const glb = fs.readFileSync(file);
  return JSON.parse(glb.subarray(20, 20 + glb.readUInt32LE(12)).toString('utf8'));
}

// The RADIOSITY_lightmap extension's RGBM pages, shown with #lightmap=rgbm, against the preview
// too: 8 bits a channel and a shared multiplier, so the same bounds.
async function checkRgbm(browser, server, dir, name, problems, bound = BOUNDS[name]) {
  const pages = glbJson(path.join(dir, 'scene.glb')).extensions?.RADIOSITY_lightmap?.pages ?? [];
  if (!pages.some((p) => p.encoded)) {
    console.log(`${name}: scene.glb has no RGBM pages (RADIOSITY_lightmap): the RGBM path is not checked`);
    return;
  }
  const page = await openPage(browser, `${server.url}/#size=preview&lightmap=rgbm`, problems);
  await checkPreview(page, path.join(dir, 'preview.png'), `${name}_rgbm`, bound);
  await page.close();
}

async function checkScene(browser, scene) {
  const dir = path.join(scratch, scene.name);
  fs.rmSync(dir, { recursive: true, force: true });
  const baked = run(['bake', path.join(sourceDir, scene.file), '--out', dir, ...scene.args]);
  console.log(`${scene.name}: baked in ${baked.seconds.toFixed(1)} s`);
  const server = await startServer(['view', dir, '--port', '0']);
  try {
    const problems = [];
    const page = await openPage(browser, `${server.url}/#size=preview`, problems);
    const base = await checkPreview(page, path.join(dir, 'preview.png'), scene.name, BOUNDS[scene.name]);
    await checkExposure(page, scene.name, base);
    await checkFalseColour(page, dir, scene.name);
    await page.screenshot({ path: path.join(scratch, `${scene.name}_page.png`) });
    await page.close();
    await checkRgbm(browser, server, dir, scene.name, problems);
    for (const p of problems) fail(`${scene.name}: ${p}`);
  } finally {
    stop(server);
  }
}

// A job server with a token; the Cornell box submitted, baked, and its view page loaded.
async function checkJobPage(browser) {
  const data = path.join(scratch, 'server');
  fs.rmSync(data, { recursive: true, force: true });
  fs.mkdirSync(data, { recursive: true });
  const token = 'viewer-test-token-0123456789';
  const tokenFile = path.join(scratch, 'token');
  fs.writeFileSync(tokenFile, token + '\n');
  const server = await startServer(['serve', '--data', data, '--listen', '127.0.0.1:0', '--token-file', tokenFile]);
  try {
    const submitted = await runBeside(['submit', path.join(sourceDir, scenes[0].file), '--server', server.url, '--token-file', tokenFile, '--wait']);
    const id = submitted.stdout.trim().split('\n')[0].trim();
    console.log(`job ${id}: baked by the server in ${submitted.seconds.toFixed(1)} s`);
    const problems = [];
    const page = await openPage(browser, `${server.url}/v1/jobs/${id}/view#token=${token}&size=preview`, problems);
    const response = await fetch(`${server.url}/v1/jobs/${id}/artifacts/preview.png`, { headers: { Authorization: `Bearer ${token}` } });
    const previewFile = path.join(scratch, 'job_preview.png');
    fs.writeFileSync(previewFile, Buffer.from(await response.arrayBuffer()));
    await checkPreview(page, previewFile, 'job', BOUNDS.cornell_box);
    for (const p of problems) fail(`job page: ${p}`);
    await page.close();
  } finally {
    stop(server);
  }
}

// Light groups: the Cornell box baked with its light (the emissive material "light" of
// cornell_box.gltf) as the group "ceiling", so that the mix at weight w is w × the all-on bake.
const GROUPS = { name: 'cornell_box_groups', file: 'tests/data/scenes/cornell_box.gltf', groups: { ceiling: ['light'] } };

async function checkLightGroups(browser) {
  const { name } = GROUPS;
  const dir = path.join(scratch, name);
  fs.rmSync(dir, { recursive: true, force: true });
  const spec = path.join(scratch, `${name}.json`);
  fs.writeFileSync(spec, JSON.stringify({ light_groups: GROUPS.groups }) + '\n');
  const baked = run(['bake', path.join(sourceDir, GROUPS.file), '--config', spec, '--out', dir]);
  const groups = glbJson(path.join(dir, 'scene.glb')).extensions?.RADIOSITY_lightmap?.groups ?? [];
  console.log(`${name}: baked in ${baked.seconds.toFixed(1)} s, scene.glb's groups: ${groups.map((g) => g.name).join(', ')}`);
  if (groups.map((g) => g.name).join() !== Object.keys(GROUPS.groups).join()) {
    fail(`${name}: scene.glb's RADIOSITY_lightmap has the groups [${groups.map((g) => g.name)}], not [${Object.keys(GROUPS.groups)}]`);
    return;
  }
  const server = await startServer(['view', dir, '--port', '0']);
  try {
    const problems = [];
    const page = await openPage(browser, `${server.url}/#size=preview`, problems);
    // Set once: a reload of the page would lose it.
    await page.evaluate(() => { window.loadedOnce = true; });
    const sliders = await page.$$eval('#groups input[type=range]', (inputs) => inputs.map((input) => ({
      id: input.id, min: input.min, max: input.max, step: input.step, value: input.value,
      label: document.querySelector(`label[for="${input.id}"]`)?.textContent,
      shown: document.getElementById(`${input.id}-value`)?.textContent, visible: input.offsetParent !== null })));
    console.log(`${name}: sliders ${JSON.stringify(sliders)}`);
    const want = JSON.stringify([{ id: 'group-0', min: '0', max: '2', step: '0.05', value: '1', label: 'ceiling' }]);
    if (JSON.stringify(sliders.map(({ id, min, max, step, value, label }) => ({ id, min, max, step, value, label }))) !== want)
      fail(`${name}: the light-group sliders are ${JSON.stringify(sliders)}, want ${want}`);
    if (!sliders.every((s) => s.visible)) fail(`${name}: a light-group slider is not shown`);

    // Weight 1 (as loaded): the all-on bake.
    const base = await checkPreview(page, path.join(dir, 'preview.png'), `${name}_w1`, BOUNDS.cornell_box);

    await setSlider(page, 'group-0', 0.5);
    const shown = await page.$eval('#group-0-value', (e) => e.textContent);
    if (!shown.includes('0.50')) fail(`${name}: at weight 0.5 the slider shows '${shown}'`);
    const half = await canvasShot(page, path.join(scratch, `${name}_w0.5.png`));
    const { median, count } = midToneRatio(base, half);
    console.log(`${name}: group weight 0.5 (shown '${shown}'): median linear ratio ${median?.toFixed(4)} over ${count} mid-tone pixels`);
    if (!(count > 1000 && Math.abs(median - 0.5) < 0.0125)) fail(`${name}: weight 0.5 gave a median ratio ${median} (want 0.5 ± 0.0125)`);
    // False colour follows the mix: half the group's texels (the legend keeps the all-on scale).
    const lightmaps = path.join(dir, 'lightmaps', 'ceiling');
    await checkFalseColour(page, dir, `${name}_w0.5`, { texel: (hit) => 0.5 * texelLux(lightmaps, hit.page, hit.uv1), query: false });

    await setSlider(page, 'group-0', 0);
    const dark = await canvasShot(page, path.join(scratch, `${name}_w0.png`));
    let lit = 0, stillLit = 0, brightest = 0;
    for (let i = 0; i < base.width * base.height; ++i) {
      const before = Math.max(...[0, 1, 2].map((c) => base.data[4 * i + c]));
      const after = Math.max(...[0, 1, 2].map((c) => dark.data[4 * i + c]));
      if (before <= BLACK) continue;
      lit += 1;
      stillLit += after > BLACK;
      brightest = Math.max(brightest, after);
    }
    console.log(`${name}: group weight 0: of ${lit} lit pixels, ${stillLit} above ${BLACK} of 255 (the brightest ${brightest})`);
    if (!(lit > 1000 && stillLit === 0)) fail(`${name}: at weight 0, ${stillLit} of ${lit} lit pixels stay above ${BLACK} of 255 (the brightest ${brightest})`);

    await setSlider(page, 'group-0', 1);
    const again = compareImages(base, await canvasShot(page, path.join(scratch, `${name}_w1_again.png`)));
    console.log(`${name}: back at weight 1: mean |ΔsRGB| ${again.mad.toFixed(4)} against the first frame`);
    if (!(again.mad <= 0.05 && again.offShare === 0)) fail(`${name}: back at weight 1 the canvas differs from the first frame (mean |ΔsRGB| ${again.mad})`);
    if (!(await page.evaluate(() => window.loadedOnce))) fail(`${name}: the page was reloaded`);
    await page.screenshot({ path: path.join(scratch, `${name}_page.png`) });
    await page.close();
    // The groups' RGBM pages (#lightmap=rgbm), mixed at weight 1, against the preview too.
    await checkRgbm(browser, server, dir, name, problems, BOUNDS.cornell_box);
    for (const p of problems) fail(`${name}: ${p}`);
  } finally {
    stop(server);
  }
}

async function main() {
  if (!fs.existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} is missing: apt-get install chromium (scripts/install-deps.sh)`);
  fs.mkdirSync(scratch, { recursive: true });
  const browser = await puppeteer.launch({
    executablePath: CHROMIUM,
    headless: true,
    // WebGL without a GPU: SwiftShader through ANGLE. Root (CI) needs --no-sandbox.
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  try {
    for (const scene of scenes) await checkScene(browser, scene);
    await checkLightGroups(browser);
    await checkJobPage(browser);
  } finally {
    await browser.close();
  }
  console.log(process.exitCode ? 'viewer test: FAILED' : 'viewer test: passed');
}

main().catch((e) => {
  console.error(`FAIL: ${e.stack ?? e}`);
  process.exit(1);
});
