// The job console (GET /v1/console, docs/http-api.md "The web console"): sign in with a token,
// submit a job, follow the client's jobs live (phase, unshot fraction, ETA, convergence), read
// their artifacts and report, open the viewer, cancel and purge. Every request carries the token
// in the Authorization header; every text from the server goes into the page as text.
const TOKEN_KEY = 'radiosity-token';
const POLL_MS = 1500;
const MAX_JOBS = 2000;
const ENDED = new Set(['succeeded', 'failed', 'cancelled']);

const $ = (id) => document.getElementById(id);
let token = sessionStorage.getItem(TOKEN_KEY) ?? '';
let selected = null;  // the id of the job whose detail is shown
let polling = null;
let refreshing = false;

class Refused extends Error {}

// A request relative to /v1/ (the page's folder), with the token.
async function api(path, options = {}) {
  const response = await fetch(path, { ...options, headers: { ...(options.headers ?? {}), Authorization: `Bearer ${token}` } });
  if (response.status === 401) {
    signOut('the server refused the token');
    throw new Refused('401');
  }
  return response;
}

// The error a refusal's JSON body gives, else its status line.
async function errorOf(response) {
  try {
    const body = await response.json();
    if (typeof body.error === 'string') return `${response.status}: ${body.error}`;
  } catch { /* not JSON */ }
  return `${response.status} ${response.statusText}`;
}

function element(tag, text, attributes = {}) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  for (const [k, v] of Object.entries(attributes)) e.setAttribute(k, v);
  return e;
}

function button(label, onClick, attributes = {}) {
  const b = element('button', label, { type: 'button', ...attributes });
  b.addEventListener('click', onClick);
  return b;
}

// --- signing in -------------------------------------------------------------------------------

async function signIn(candidate) {
  token = candidate;
  const status = $('sign-in-status');
  status.textContent = 'checking…';
  let response;
  try {
    response = await fetch('jobs?limit=1', { headers: { Authorization: `Bearer ${token}` } });
  } catch (e) {
    status.textContent = `the server does not answer: ${e.message}`;
    return;
  }
  if (response.status === 401) {
    token = '';
    status.textContent = 'the server refused this token';
    return;
  }
  if (!response.ok) {
    status.textContent = await errorOf(response);
    return;
  }
  sessionStorage.setItem(TOKEN_KEY, token);
  status.textContent = '';
  showConsole(true);
  refresh();
  polling = setInterval(refresh, POLL_MS);
}

function signOut(why = '') {
  token = '';
  sessionStorage.removeItem(TOKEN_KEY);
  clearInterval(polling);
  polling = null;
  selected = null;
  showConsole(false);
  $('sign-in-status').textContent = why;
}

function showConsole(on) {
  $('console').hidden = !on;
  $('sign-in-box').hidden = on;
  $('sign-out').hidden = !on;
  if (!on) {
    $('jobs').tBodies[0].replaceChildren();
    $('detail').hidden = true;
  }
}

// --- submitting -------------------------------------------------------------------------------

async function submit(event) {
  event.preventDefault();
  const status = $('submit-status');
  const scene = $('scene').files[0];
  if (!scene) {
    status.textContent = 'choose a scene';
    return;
  }
  const spec = $('spec').value.trim();
  if (spec) {
    try {
      JSON.parse(spec);
    } catch (e) {
      status.textContent = `the job spec is not JSON: ${e.message}`;
      return;
    }
  }
  const form = new FormData();
  form.append('scene', scene, scene.name);
  for (const f of $('files').files) form.append('file', f, f.name);
  if (spec) form.append('spec', new Blob([spec], { type: 'application/json' }), 'spec.json');
  status.textContent = `uploading ${scene.name}…`;
  try {
    const response = await api('jobs', { method: 'POST', body: form });
    if (!response.ok) {
      status.textContent = `refused: ${await errorOf(response)}`;
      return;
    }
    const job = await response.json();
    status.textContent = `submitted: job ${job.id}`;
    selected = job.id;
    $('submit').reset();
    await refresh();
  } catch (e) {
    if (!(e instanceof Refused)) status.textContent = `the upload failed: ${e.message}`;
  }
}

// --- the job list ---------------------------------------------------------------------------

async function listJobs() {
  const jobs = [];
  let after = null;
  do {
    const response = await api(`jobs?limit=500${after ? `&after=${encodeURIComponent(after)}` : ''}`);
    if (!response.ok) throw new Error(await errorOf(response));
    const page = await response.json();
    jobs.push(...page.jobs);
    after = page.next;
  } while (after && jobs.length < MAX_JOBS);
  return { jobs: jobs.reverse(), more: Boolean(after) };  // newest first
}

function percent(fraction) {
  return typeof fraction === 'number' ? `${(100 * fraction).toPrecision(3)}%` : '';
}

function duration(seconds) {
  if (typeof seconds !== 'number' || !Number.isFinite(seconds)) return '';
  if (seconds < 90) return `${Math.round(seconds)} s`;
  if (seconds < 5400) return `${Math.round(seconds / 60)} min`;
  return `${(seconds / 3600).toFixed(1)} h`;
}

// The unshot fraction against time, log scale, as a small SVG line.
function sparkline(series) {
  const svgNs = 'http://www.w3.org/2000/svg';
  const svg = document.createElementNS(svgNs, 'svg');
  svg.setAttribute('class', 'spark');
  svg.setAttribute('viewBox', '0 0 120 28');
  const points = (series ?? []).filter((p) => p.unshot_fraction > 0 && Number.isFinite(p.t_s));
  if (points.length < 2) return svg;
  const t1 = Math.max(...points.map((p) => p.t_s)) || 1;
  const logs = points.map((p) => Math.log10(p.unshot_fraction));
  const lo = Math.min(...logs), hi = Math.max(...logs);
  const span = hi - lo || 1;
  const line = document.createElementNS(svgNs, 'polyline');
  line.setAttribute('points', points.map((p, i) => `${(118 * p.t_s / t1 + 1).toFixed(1)},${(26 - 24 * (logs[i] - lo) / span).toFixed(1)}`).join(' '));
  svg.append(line);
  const title = document.createElementNS(svgNs, 'title');
  title.textContent = `unshot ${percent(points[0].unshot_fraction)} → ${percent(points.at(-1).unshot_fraction)} in ${duration(t1)}`;
  svg.append(title);
  return svg;
}

function jobRow(job) {
  const p = job.progress ?? {};
  const row = element('tr', undefined, { 'data-id': job.id, 'data-state': job.state });
  if (job.id === selected) row.classList.add('selected');
  const id = element('td');
  id.append(button(job.id.slice(0, 8), () => select(job.id), { class: 'link', title: job.id }));
  row.append(id, element('td', job.scene ?? ''), element('td', job.state, { class: `state ${job.state}` }),
             element('td', p.phase ?? ''), element('td', percent(p.unshot_fraction)),
             element('td', ENDED.has(job.state) ? '' : duration(p.solve_eta_s)));
  const curve = element('td');
  curve.append(sparkline(p.series));
  const actions = element('td');
  if (!ENDED.has(job.state)) actions.append(button('cancel', () => cancel(job.id), { class: 'cancel' }));
  else actions.append(button('purge', () => purge(job.id), { class: 'purge' }));
  row.append(curve, actions);
  return row;
}

async function refresh() {
  if (refreshing || !token) return;
  refreshing = true;
  try {
    const { jobs, more } = await listJobs();
    $('jobs').tBodies[0].replaceChildren(...jobs.map(jobRow));
    $('jobs-count').textContent = `(${jobs.length}${more ? '+' : ''})`;
    $('jobs-status').textContent = jobs.length ? '' : 'no jobs yet';
    const shown = jobs.find((j) => j.id === selected);
    if (shown) await showDetail(shown);
    else $('detail').hidden = true;
  } catch (e) {
    if (!(e instanceof Refused)) $('jobs-status').textContent = `the job list did not load: ${e.message}`;
  } finally {
    refreshing = false;
  }
}

async function cancel(id) {
  try {
    const response = await api(`jobs/${id}`, { method: 'DELETE' });
    if (!response.ok) $('jobs-status').textContent = `cancel refused: ${await errorOf(response)}`;
    await refresh();
  } catch (e) {
    if (!(e instanceof Refused)) $('jobs-status').textContent = `cancel failed: ${e.message}`;
  }
}

async function purge(id) {
  try {
    const response = await api(`jobs/${id}?purge=true`, { method: 'DELETE' });
    if (!response.ok) $('jobs-status').textContent = `purge refused: ${await errorOf(response)}`;
    if (selected === id) selected = null;
    await refresh();
  } catch (e) {
    if (!(e instanceof Refused)) $('jobs-status').textContent = `purge failed: ${e.message}`;
  }
}

// --- one job ----------------------------------------------------------------------------------

let detailState = { id: null, state: null };

async function select(id) {
  selected = id;
  detailState = { id: null, state: null };
  await refresh();
}

async function download(id, name) {
  const response = await api(`jobs/${id}/artifacts/${name.split('/').map(encodeURIComponent).join('/')}`);
  if (!response.ok) {
    $('detail-message').textContent = `${name}: ${await errorOf(response)}`;
    return;
  }
  const url = URL.createObjectURL(await response.blob());
  const a = element('a', undefined, { href: url, download: name.split('/').at(-1) });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60000);
}

// The detail is read again only when the job's state changes: its artifacts and report are
// final once it has ended.
async function showDetail(job) {
  $('detail').hidden = false;
  $('detail-id').textContent = job.id;
  $('detail-message').textContent = job.message ? `${job.state}: ${job.message}` : job.state;
  if (detailState.id === job.id && detailState.state === job.state) return;
  detailState = { id: job.id, state: job.state };
  const links = $('detail-links');
  links.replaceChildren();
  const list = $('artifacts');
  list.replaceChildren();
  const report = $('report');
  report.hidden = true;
  $('report-title').hidden = true;
  if (job.state !== 'succeeded') return;
  // The viewer reads the token from the fragment, which the browser never sends.
  links.append(element('a', 'open the viewer', { href: `jobs/${job.id}/view#token=${encodeURIComponent(token)}`, target: '_blank', rel: 'noopener', id: 'viewer-link' }));
  const artifacts = await api(`jobs/${job.id}/artifacts`);
  if (artifacts.ok) {
    for (const a of (await artifacts.json()).artifacts) {
      const item = element('li');
      item.append(button(a.name, () => download(job.id, a.name), { class: 'link' }), element('span', ` ${a.bytes} bytes`));
      list.append(item);
    }
  }
  // The report has no script and its pictures inline; in a sandboxed frame it runs nothing.
  const html = await api(`jobs/${job.id}/report`);
  if (html.ok) {
    report.srcdoc = await html.text();
    report.hidden = false;
    $('report-title').hidden = false;
  }
}

// --- start ------------------------------------------------------------------------------------

$('sign-in').addEventListener('submit', (e) => {
  e.preventDefault();
  signIn($('token').value.trim());
  $('token').value = '';
});
$('sign-out').addEventListener('click', () => signOut());
$('submit').addEventListener('submit', submit);
if (token) signIn(token);
