// The job console (GET /v1/console) in headless Chromium, against a real `radiosity serve` with a
// token on loopback:
//   node tests/browser/console_test.mjs RADIOSITY SOURCE_DIR SCRATCH_DIR
// The server's root leads to the console; a wrong token is refused and the console stays shut;
// the right one opens it. The Cornell box is submitted through the form (scene file and spec):
// its row must show it running with a phase and an unshot fraction, then succeeded with a
// convergence curve; its detail lists the artifacts the API lists, one downloads with the API's
// bytes, the report shows in a sandboxed frame with its pictures, and the viewer link carries the
// token in its fragment. A second job (the classroom) is cancelled from its row and then purged.
// Any console error, page error, failed request or HTTP error but the wrong token's one 401 fails
// it. A screenshot is left in SCRATCH_DIR/console.png.
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import readline from 'node:readline';

const [radiosity, sourceDir, scratch] = process.argv.slice(2).map((p) => path.resolve(p));
const tools = createRequire(path.join(sourceDir, 'tests/tools/package.json'));
const puppeteer = tools('puppeteer-core');
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
const TOKEN = 'console-test-token-0123456789abcdef';

function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exitCode = 1;
}

function startServer(args) {
  const child = spawn(radiosity, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  child.stderr.on('data', (d) => { stderr = (stderr + d).slice(-4000); });
  return new Promise((resolve, reject) => {
    readline.createInterface({ input: child.stdout }).once('line', (line) => {
      const url = line.match(/http:\/\/\S+/)?.[0];
      url ? resolve({ child, url: url.replace(/\/$/, '') }) : reject(new Error(`unexpected first line: ${line}`));
    });
    child.once('exit', (code) => reject(new Error(`radiosity serve exited ${code}: ${stderr}`)));
  });
}

async function api(server, route, options = {}) {
  return fetch(`${server.url}/v1/${route}`, { ...options, headers: { Authorization: `Bearer ${TOKEN}` } });
}

// Polls the row of job `id` until `until(row)` holds; returns every row state seen on the way.
async function watchRow(page, id, until, timeoutMs) {
  const seen = [];
  const t0 = Date.now();
  while (Date.now() - t0 < timeoutMs) {
    const row = await page.evaluate((jobId) => {
      const tr = document.querySelector(`#jobs tr[data-id="${jobId}"]`);
      if (!tr) return null;
      const cells = [...tr.cells].map((c) => c.textContent);
      const line = tr.querySelector('svg.spark polyline');
      return { state: tr.dataset.state, phase: cells[3], unshot: cells[4], curve: line ? line.getAttribute('points').split(' ').length : 0 };
    }, id);
    if (row) seen.push(row);
    if (row && until(row)) return seen;
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error(`job ${id}: timed out; last seen ${JSON.stringify(seen.at(-1))}`);
}

async function waitForFile(file, timeoutMs) {
  const t0 = Date.now();
  while (Date.now() - t0 < timeoutMs) {
    if (fs.existsSync(file) && !fs.existsSync(`${file}.crdownload`)) return true;
    await new Promise((r) => setTimeout(r, 100));
  }
  return false;
}

async function submitThroughTheForm(page, scene, spec) {
  await (await page.$('#scene')).uploadFile(scene);
  await page.$eval('#spec', (e, text) => { e.value = text; }, spec);
  await page.click('#submit button[type=submit]');
  await page.waitForFunction(() => /^submitted: job [0-9a-f]{32}$/.test(document.getElementById('submit-status').textContent) ||
                                   /refused|failed/.test(document.getElementById('submit-status').textContent), { timeout: 60000 });
  const status = await page.$eval('#submit-status', (e) => e.textContent);
  const id = status.match(/[0-9a-f]{32}/)?.[0];
  if (!id) throw new Error(`the submission was not accepted: ${status}`);
  return id;
}

async function main() {
  if (!fs.existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} is missing: apt-get install chromium (scripts/install-deps.sh)`);
  fs.rmSync(scratch, { recursive: true, force: true });
  fs.mkdirSync(scratch, { recursive: true });
  const tokenFile = path.join(scratch, 'token');
  fs.writeFileSync(tokenFile, `${TOKEN}\n`);
  const server = await startServer(['serve', '--data', path.join(scratch, 'data'), '--listen', '127.0.0.1:0', '--token-file', tokenFile]);
  const browser = await puppeteer.launch({ executablePath: CHROMIUM, headless: true, args: ['--no-sandbox'] });
  const problems = [];
  // The wrong token's 401: its response and the console line Chromium prints for it.
  let expected401 = 0;
  let expected401Lines = 0;
  try {
    const page = await browser.newPage();
    page.on('console', (m) => {
      if (m.type() !== 'error') return;
      if (expected401Lines > 0 && /status of 401/.test(m.text())) { expected401Lines -= 1; return; }
      problems.push(`console error: ${m.text()}`);
    });
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
    page.on('response', (r) => {
      if (r.status() === 401 && expected401 > 0) { expected401 -= 1; return; }
      if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`);
    });
    await page.setViewport({ width: 1200, height: 1400, deviceScaleFactor: 1 });
    const downloads = path.join(scratch, 'downloads');
    fs.mkdirSync(downloads);
    const cdp = await page.createCDPSession();
    await cdp.send('Page.setDownloadBehavior', { behavior: 'allow', downloadPath: downloads });

    await page.goto(`${server.url}/`, { waitUntil: 'load' });
    if (!page.url().endsWith('/v1/console')) fail(`the root led to ${page.url()}, not the console`);
    if (!(await page.$eval('#console', (e) => e.hidden))) fail('the console shows before signing in');

    expected401 = 1;
    expected401Lines = 1;
    await page.type('#token', 'not-the-token');
    await page.click('#sign-in button[type=submit]');
    await page.waitForFunction(() => document.getElementById('sign-in-status').textContent.includes('refused'), { timeout: 10000 });
    if (!(await page.$eval('#console', (e) => e.hidden))) fail('a wrong token opened the console');
    if (expected401 !== 0) fail('the wrong token was not sent and refused');
    await page.type('#token', TOKEN);
    await page.click('#sign-in button[type=submit]');
    await page.waitForFunction(() => !document.getElementById('console').hidden, { timeout: 10000 });

    const cornell = path.join(sourceDir, 'examples/cornell_box.gltf');
    const id = await submitThroughTheForm(page, cornell, '{"residual": 0.01}');
    console.log(`job ${id} submitted through the form`);
    const seen = await watchRow(page, id, (r) => ['succeeded', 'failed', 'cancelled'].includes(r.state), 300000);
    const final = seen.at(-1);
    if (final.state !== 'succeeded') fail(`job ${id} ended ${final.state}: ${await page.$eval('#detail-message', (e) => e.textContent)}`);
    const running = seen.filter((r) => r.state === 'running' && r.phase && r.unshot.endsWith('%'));
    console.log(`job ${id}: ${seen.length} polls, ${running.length} running with a phase and an unshot fraction ` +
                `(${[...new Set(running.map((r) => r.phase))].join(', ')}); convergence curve of ${final.curve} points`);
    if (running.length === 0) fail('the row never showed the job running with its phase and unshot fraction');
    if (final.curve < 2) fail('no convergence curve for the finished job');

    // Its detail: the artifacts the API lists, one downloaded, the report, the viewer link.
    await page.waitForFunction(() => document.querySelectorAll('#artifacts li').length > 0, { timeout: 30000 });
    const listed = await page.$$eval('#artifacts li button', (all) => all.map((b) => b.textContent));
    const fromApi = (await (await api(server, `jobs/${id}/artifacts`)).json()).artifacts.map((a) => a.name);
    if (JSON.stringify(listed) !== JSON.stringify(fromApi)) fail(`artifacts shown ${listed.join(', ')}; the API lists ${fromApi.join(', ')}`);
    for (const name of ['scene.glb', 'report.json', 'preview.png', 'report.html'])
      if (!listed.includes(name)) fail(`${name} is not among the artifacts shown`);
    const [reportButton] = await page.$$('xpath/.//ul[@id="artifacts"]//button[text()="report.json"]');
    await reportButton.click();
    const downloaded = path.join(downloads, 'report.json');
    if (!(await waitForFile(downloaded, 15000))) fail('report.json did not download');
    else {
      const want = Buffer.from(await (await api(server, `jobs/${id}/artifacts/report.json`)).arrayBuffer());
      if (!fs.readFileSync(downloaded).equals(want)) fail('the downloaded report.json is not the artifact');
    }
    await page.waitForFunction(() => !document.getElementById('report').hidden, { timeout: 30000 });
    const sandbox = await page.$eval('#report', (e) => e.getAttribute('sandbox'));
    if (sandbox !== '') fail(`the report's frame has sandbox="${sandbox}", not a full sandbox`);
    const frame = page.frames().find((f) => f !== page.mainFrame());
    await frame.waitForFunction(() => document.images.length > 0 && [...document.images].every((i) => i.complete), { timeout: 30000 });
    const pictures = await frame.$$eval('img', (all) => all.map((i) => i.naturalWidth));
    console.log(`report: ${pictures.length} pictures in the frame`);
    if (pictures.some((w) => !(w > 0))) fail('a picture of the report did not load');
    const viewer = await page.$eval('#viewer-link', (a) => a.getAttribute('href'));
    if (viewer !== `jobs/${id}/view#token=${TOKEN}`) fail(`the viewer link is ${viewer}`);
    await page.screenshot({ path: path.join(scratch, 'console.png'), fullPage: true });

    // A second job, cancelled from its row, then purged.
    const classroom = path.join(sourceDir, 'tests/data/scenes/classroom.glb');
    const second = await submitThroughTheForm(page, classroom, '');
    await page.waitForSelector(`#jobs tr[data-id="${second}"] button.cancel`, { timeout: 30000 });
    await page.click(`#jobs tr[data-id="${second}"] button.cancel`);
    await watchRow(page, second, (r) => r.state === 'cancelled', 120000);
    console.log(`job ${second}: cancelled from its row`);
    await page.click(`#jobs tr[data-id="${second}"] button.purge`);
    await page.waitForFunction((jobId) => !document.querySelector(`#jobs tr[data-id="${jobId}"]`), { timeout: 30000 }, second);
    if ((await api(server, `jobs/${second}`)).status !== 404) fail('the purged job is still there');

    await page.click('#sign-out');
    if (!(await page.$eval('#console', (e) => e.hidden))) fail('signing out left the console open');
    if (await page.evaluate(() => sessionStorage.length) !== 0) fail('signing out left the token in the tab');
  } finally {
    await browser.close();
    server.child.kill('SIGTERM');
  }
  for (const p of problems) fail(p);
  console.log(process.exitCode ? 'console test: FAILED' : 'console test: passed');
}

main().catch((e) => {
  console.error(`FAIL: ${e.stack ?? e}`);
  process.exit(1);
});
