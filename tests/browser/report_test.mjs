// report.html in headless Chromium:
//   node tests/browser/report_test.mjs RADIOSITY RENDER_REPORT SOURCE_DIR SCRATCH_DIR
// Bakes the Cornell box, and renders a copy of its folder with the constructed `lighting` of
// tests/data/report/lighting.json (grids, a task area, a room, luminaires; hostile names) through
// tools/render_report. Each report is opened as a file and as `radiosity view`'s /report (the
// served page: pictures inlined, the no-script policy enforced) and fails on any console error,
// page error, failed request or picture that does not load; then every table value in the DOM
// (data-pointer into report.json) must equal report.json's and show it to its decimals; the
// hostile names must read as text; the printed PDF must have a page per section. Screenshots and
// the PDFs are left in SCRATCH_DIR.
import { spawn, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import readline from 'node:readline';
import { pathToFileURL } from 'node:url';

const [radiosity, renderReport, sourceDir, scratch] = process.argv.slice(2).map((p) => path.resolve(p));
const tools = createRequire(path.join(sourceDir, 'tests/tools/package.json'));
const puppeteer = tools('puppeteer-core');
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
const SECTIONS = 6;  // summary, illuminance, pictures, plan, convergence, validation: a page each at least

function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exitCode = 1;
}

function run(program, args) {
  const result = spawnSync(program, args, { encoding: 'utf8', maxBuffer: 64 << 20 });
  if (result.status !== 0) throw new Error(`${program} ${args.join(' ')} exited ${result.status}: ${result.stderr.slice(-2000)}`);
  return result.stdout;
}

function startView(dir) {
  const child = spawn(radiosity, ['view', dir, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
  return new Promise((resolve, reject) => {
    readline.createInterface({ input: child.stdout }).once('line', (line) => {
      const url = line.match(/http:\/\/\S+/)?.[0];
      url ? resolve({ child, url: url.replace(/\/$/, '') }) : reject(new Error(`unexpected first line: ${line}`));
    });
    child.once('exit', (code) => reject(new Error(`radiosity view exited ${code}`)));
  });
}

function resolvePointer(json, pointer) {
  return pointer.split('/').slice(1).map((t) => t.replace(/~1/g, '/').replace(/~0/g, '~'))
    .reduce((at, key) => (at === undefined ? undefined : at[key]), json);
}

async function openReport(browser, url, problems) {
  const page = await browser.newPage();
  page.on('console', (m) => m.type() === 'error' && problems.push(`console error: ${m.text()}`));
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => r.status() >= 400 && problems.push(`HTTP ${r.status()}: ${r.url()}`));
  page.on('dialog', (d) => { problems.push(`a dialog opened: ${d.message()}`); d.dismiss(); });
  await page.setViewport({ width: 900, height: 1200, deviceScaleFactor: 1 });
  const response = await page.goto(url, { waitUntil: 'load' });
  return { page, response };
}

// The DOM's numbers against report.json; returns how many were compared.
async function checkNumbers(page, report, name) {
  const cells = await page.$$eval('[data-pointer]', (all) => all.map((e) => ({
    pointer: e.dataset.pointer, value: e.dataset.value, decimals: e.dataset.decimals, text: e.textContent })));
  for (const c of cells) {
    const want = resolvePointer(report, c.pointer);
    if (typeof want !== 'number') { fail(`${name}: ${c.pointer} is not a number in report.json`); continue; }
    if (Number(c.value) !== want) fail(`${name}: ${c.pointer}: data-value ${c.value}, report.json ${want}`);
    if (c.decimals !== undefined) {
      const d = Number(c.decimals);
      if (!(Math.abs(Number(c.text) - want) <= 0.5 * 10 ** -d + 1e-12)) fail(`${name}: ${c.pointer} shows ${c.text}, report.json ${want}`);
    }
  }
  return cells.length;
}

async function checkPictures(page, name) {
  const images = await page.$$eval('img', (all) => all.map((i) => ({ src: i.getAttribute('src').slice(0, 60), ok: i.complete && i.naturalWidth > 0 })));
  for (const i of images) if (!i.ok) fail(`${name}: picture ${i.src} did not load`);
  return images.length;
}

async function pdfPages(page, file) {
  await page.pdf({ path: file, format: 'A4', printBackground: true });
  return (fs.readFileSync(file, 'latin1').match(/\/Type\s*\/Page[^s]/g) ?? []).length;
}

async function checkReport(browser, dir, name, expect) {
  const report = JSON.parse(fs.readFileSync(path.join(dir, 'report.json'), 'utf8'));
  const server = await startView(dir);
  try {
    for (const [how, url] of [['file', pathToFileURL(path.join(dir, 'report.html')).href], ['served', `${server.url}/report`]]) {
      const problems = [];
      const { page, response } = await openReport(browser, url, problems);
      const label = `${name} (${how})`;
      if (how === 'served') {
        const policy = response.headers()['content-security-policy'] ?? '';
        if (!policy.includes("default-src 'none'") || policy.includes('script')) fail(`${label}: policy '${policy}'`);
      }
      const numbers = await checkNumbers(page, report, label);
      const pictures = await checkPictures(page, label);
      if (numbers < expect.numbers) fail(`${label}: ${numbers} numbers in the DOM, expected at least ${expect.numbers}`);
      if (pictures !== expect.pictures) fail(`${label}: ${pictures} pictures, expected ${expect.pictures}`);
      const scripts = await page.$$eval('script', (s) => s.length);
      if (scripts !== 0) fail(`${label}: ${scripts} script elements`);
      if (expect.text) {
        const body = await page.$eval('body', (b) => b.innerText);
        for (const t of expect.text) if (!body.includes(t)) fail(`${label}: the page does not read '${t}'`);
      }
      await page.screenshot({ path: path.join(scratch, `${name}_${how}.png`), fullPage: true });
      const pages = await pdfPages(page, path.join(scratch, `${name}_${how}.pdf`));
      if (pages < SECTIONS) fail(`${label}: printed on ${pages} A4 pages, fewer than its ${SECTIONS} sections`);
      console.log(`${label}: ${numbers} numbers equal report.json's, ${pictures} pictures, ${pages} A4 pages`);
      for (const p of problems) fail(`${label}: ${p}`);
      await page.close();
    }
  } finally {
    server.child.kill('SIGTERM');
  }
}

async function main() {
  if (!fs.existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} is missing: apt-get install chromium (scripts/install-deps.sh)`);
  fs.mkdirSync(scratch, { recursive: true });
  const baked = path.join(scratch, 'cornell_box');
  fs.rmSync(baked, { recursive: true, force: true });
  run(radiosity, ['bake', path.join(sourceDir, 'tests/data/scenes/cornell_box.gltf'), '--out', baked]);
  const lit = path.join(scratch, 'with_lighting');
  fs.rmSync(lit, { recursive: true, force: true });
  fs.cpSync(baked, lit, { recursive: true });
  const lighting = path.join(sourceDir, 'tests/data/report/lighting.json');
  run(renderReport, [lit, lighting]);
  const grids = JSON.parse(fs.readFileSync(lighting, 'utf8')).grids.length;

  const browser = await puppeteer.launch({ executablePath: CHROMIUM, headless: true, args: ['--no-sandbox'] });
  try {
    // preview, its false colour, the convergence plot; and with lighting, a plan per grid.
    await checkReport(browser, baked, 'cornell_box', { numbers: 12, pictures: 3 });
    await checkReport(browser, lit, 'with_lighting', {
      numbers: 12 + 7 * grids, pictures: 3 + grids,
      text: ['Task <img src=x onerror=alert(1)>', 'Classroom <b>1</b>', 'Desk "A" & <co>', 'recessed<script>.ies', 'CIE 171:2006'],
    });
  } finally {
    await browser.close();
  }
  console.log(process.exitCode ? 'report test: FAILED' : 'report test: passed');
}

main().catch((e) => {
  console.error(`FAIL: ${e.stack ?? e}`);
  process.exit(1);
});
