// The page: the method form generated from GET /v1/info, an upload, its job followed through the
// event stream, the result beside the input in 3D, and the list of jobs.
import { apiKey, ApiError, call, followEvents, fileNameOf, getJson } from './api.js';
import { CLASSES, Viewer, classCounts, loadMeshFile } from './viewer.js';

const $ = (id) => document.getElementById(id);
const TERMINAL = new Set(['succeeded', 'failed', 'cancelled']);
// inputs: the bytes of the uploads made from this page (job id -> {bytes, format}), for their input view.
const state = {
  info: null, file: null, fileBytes: null, inputs: new Map(), thumbs: new Map(), shown: null, job: null, follow: null, resultUrl: null, nextPage: null,
};
let viewer = null;

function notice(text) {
  $('notice').textContent = text ?? '';
  $('notice').hidden = !text;
}

function formatOf(fileName) {
  const ext = fileName.toLowerCase().split('.').pop();
  return state.info?.input_formats.includes(ext) ? ext : null;
}

const kib = (bytes) => (bytes >= 1 << 20 ? `${(bytes / (1 << 20)).toFixed(1)} MiB` : `${Math.ceil(bytes / 1024)} KiB`);

// --- The form: one field per parameter of the chosen method, as /v1/info describes it.
function methodFields(method) {
  const box = $('method-params');
  box.querySelectorAll('.row, .hint').forEach((e) => e.remove());
  $('method-description').textContent = method.description;
  for (const [name, p] of Object.entries(method.parameters)) {
    const row = document.createElement('div');
    row.className = 'row';
    const label = document.createElement('label');
    label.htmlFor = `param-${name}`;
    label.textContent = name;
    const input = document.createElement('input');
    Object.assign(input, { id: `param-${name}`, name, type: 'number', value: p.default, required: true });
    input.step = p.type === 'integer' ? '1' : 'any';
    const min = p.minimum ?? p.exclusiveMinimum, max = p.maximum ?? p.exclusiveMaximum;
    if (min !== undefined) input.min = min;
    if (max !== undefined) input.max = max;
    input.setAttribute('aria-describedby', `param-${name}-hint`);
    const unit = document.createElement('span');
    unit.className = 'unit';
    unit.textContent = p.unit ?? '';
    row.append(label, input, unit);
    const hint = document.createElement('p');
    hint.className = 'hint';
    hint.id = `param-${name}-hint`;
    const range = `${p.exclusiveMinimum !== undefined ? '>' : '≥'} ${min ?? '-∞'}, ${p.exclusiveMaximum !== undefined ? '<' : '≤'} ${max ?? '∞'}`;
    hint.textContent = `${p.description} (${range}; default ${p.default})`;
    box.append(row, hint);
  }
}

function buildForm(info) {
  $('version').textContent = `version ${info.version}`;
  $('drop-help').textContent = `${info.input_formats.join(', ')}; up to ${kib(info.limits.max_upload_bytes)}`;
  const methods = $('method');
  methods.replaceChildren(...info.methods.map((m) => new Option(m.default ? `${m.name} (default)` : m.name, m.name, m.default, m.default)));
  const output = $('output');
  output.replaceChildren(new Option('as the input', ''),
    ...info.output_formats.map((f) => new Option(f, f)));
  const chosen = () => info.methods.find((m) => m.name === methods.value);
  methods.onchange = () => methodFields(chosen());
  methodFields(chosen());
}

function submitQuery() {
  const q = new URLSearchParams({ format: formatOf(state.file.name), method: $('method').value });
  $('method-params').querySelectorAll('input').forEach((i) => q.set(i.name, i.value));
  if ($('output').value) q.set('output', $('output').value);
  if ($('draco').checked) q.set('draco', 'true');
  return q;
}

// --- The file: dropped or picked; read once (sent as it is, and shown as the input).
async function chooseFile(file) {
  if (!file) return;
  if (!formatOf(file.name)) {
    notice(`${file.name}: the service reads ${state.info?.input_formats.join(', ')} files`);
    return;
  }
  notice(null);
  state.file = file;
  state.fileBytes = await file.arrayBuffer();
  $('file-name').textContent = `${file.name} (${kib(file.size)})`;
  $('submit').disabled = false;
}

function wireUpload() {
  const drop = $('drop');
  $('file').onchange = () => chooseFile($('file').files[0]);
  drop.onkeydown = (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); $('file').click(); } };
  drop.ondragover = (e) => { e.preventDefault(); drop.classList.add('over'); };
  drop.ondragleave = () => drop.classList.remove('over');
  drop.ondrop = (e) => { e.preventDefault(); drop.classList.remove('over'); chooseFile(e.dataTransfer.files[0]); };
  $('params').onsubmit = async (e) => {
    e.preventDefault();
    if (!state.file) return;
    $('submit').disabled = true;
    try {
      const res = await call(`/v1/jobs?${submitQuery()}`, { method: 'POST', body: state.fileBytes,
        headers: { 'Content-Type': 'application/octet-stream' } });
      const job = await res.json();
      state.inputs.set(job.id, { bytes: state.fileBytes, format: formatOf(state.file.name) });
      openJob(job);
      refreshJobs();
    } catch (err) {
      showJobPanel(null);
      problem(err.message);
    } finally {
      $('submit').disabled = false;
    }
  };
}

// --- The job: progress from its event stream (polling if the stream ends early).
function problem(text) {
  $('problem').textContent = text ?? '';
  $('problem').hidden = !text;
}

function showJobPanel(job) {
  state.shown = job?.id ?? null;  // the job whose progress the panel shows
  $('job-panel').hidden = false;
  $('job-id').textContent = job?.id ?? '';
  problem(null);
}

function seconds(from, to = Date.now()) {
  return Math.max(0, (to - Date.parse(from)) / 1000).toFixed(1);
}

function showProgress(job) {
  // A late answer about another job (a DELETE's, or a poll's, sent before another job was
  // opened) never takes the panel over, and one about this job never takes a finished job back.
  if (job.id !== state.shown) return;
  if (state.job?.id === job.id && TERMINAL.has(state.job.state) && !TERMINAL.has(job.state)) return;
  state.job = job;
  const stage = job.stage === 'denoise' && job.iterations_total ? `denoise, iteration ${job.iteration} of ${job.iterations_total}` : job.stage;
  $('job-state').textContent = job.state === 'queued' ? `queued, ${job.queue_position + 1} in line` : job.state === 'running' ? `running: ${stage}` : job.state;
  $('progress').value = job.progress;
  $('progress-text').textContent = `${Math.round(job.progress * 100)} %`;
  const run = job.statistics?.seconds?.run;
  $('job-elapsed').textContent = run !== undefined ? `ran ${run.toFixed(2)} s` : job.started_at ? `running for ${seconds(job.started_at)} s` : `waiting for ${seconds(job.created_at)} s`;
  $('cancel').hidden = TERMINAL.has(job.state);
  if (job.state === 'failed') problem(job.error?.detail ?? 'the job failed');
  if (job.state === 'cancelled') problem(null);
  document.body.dataset.job = job.state;
}

async function follow(id, controller) {
  let job = null;
  try {
    job = await followEvents(id, (j) => showProgress(j), controller.signal);
  } catch (err) {
    if (controller.signal.aborted) return;
    if (err instanceof ApiError) return problem(err.message);
  }
  while (!controller.signal.aborted && !(job && TERMINAL.has(job.state))) {  // the stream ended first
    await new Promise((r) => setTimeout(r, 500));
    job = await getJson(`/v1/jobs/${id}`);
    showProgress(job);
  }
  if (!controller.signal.aborted && job.state === 'succeeded') await showResult(job);
}

function openJob(job) {
  state.follow?.abort();
  const controller = (state.follow = new AbortController());
  showJobPanel(job);
  $('result-panel').hidden = true;
  showProgress(job);
  follow(job.id, controller).catch((err) => problem(err.message));
}

// --- The result: fetched once, shown beside the input, offered for download as those bytes.
async function showResult(job) {
  const t0 = performance.now();
  const res = await call(job.links.result);
  const bytes = await res.arrayBuffer();
  const t1 = performance.now();
  if (state.resultUrl) URL.revokeObjectURL(state.resultUrl);
  state.resultUrl = URL.createObjectURL(new Blob([bytes], { type: res.headers.get('Content-Type') }));
  const link = $('download');
  link.href = state.resultUrl;
  link.download = fileNameOf(res, `${job.id}.${job.result.format}`);
  link.textContent = `Download ${job.result.format} (${kib(bytes.byteLength)})`;
  $('result-panel').hidden = false;
  if (!viewer) {
    viewer = new Viewer($('view-input'), $('view-result'));
    // The controls as they stand (a reload may have kept their values).
    viewer.apply({ color: $('color').value, shading: $('shading').value, wireframe: $('wireframe').checked });
    $('ramp').hidden = !$('color').value.startsWith('saliency');
  }
  const input = state.inputs.get(job.id);
  $('input-missing').hidden = Boolean(input);
  viewer.set(0, input ? await loadMeshFile(input.bytes, input.format) : null);
  const t2 = performance.now();
  const result = await loadMeshFile(bytes, job.result.format, true);
  const t3 = performance.now();
  viewer.set(1, result);
  viewer.resetView();
  $('view-input').dataset.triangles = viewer.triangles(0);
  $('view-result').dataset.triangles = viewer.triangles(1);
  showLegend(classCounts(result));
  showStatistics(job.statistics);
  const t4 = performance.now();
  // Where the time went, for bench/page.mjs: download, input parse, result parse, colour and counts.
  document.body.dataset.timing = JSON.stringify({ download_ms: t1 - t0, input_ms: t2 - t1, parse_ms: t3 - t2, colour_ms: t4 - t3 });
  document.body.dataset.view = 'ready';
}

function showLegend(counts) {
  $('legend').replaceChildren(...CLASSES.map((c) => {
    const li = document.createElement('li');
    li.dataset.class = c.name;
    li.dataset.count = counts?.[c.name] ?? 0;
    const swatch = document.createElement('span');
    swatch.className = 'swatch';
    swatch.style.background = `rgb(${c.color.map((v) => Math.round(v * 255)).join(' ')})`;
    li.append(swatch, `${c.name}: ${(counts?.[c.name] ?? 0).toLocaleString('en')}`);
    return li;
  }));
}

function showStatistics(stats) {
  const rows = [];
  const add = (name, value) => {
    const tr = document.createElement('tr');
    const th = document.createElement('th');
    th.scope = 'row';
    th.textContent = name;
    const td = document.createElement('td');
    td.textContent = typeof value === 'number' && !Number.isInteger(value) ? value.toPrecision(4) : String(value);
    tr.append(th, td);
    rows.push(tr);
  };
  for (const [name, value] of Object.entries(stats ?? {})) {
    if (name === 'seconds') continue;
    add(name.replaceAll('_', ' '), value);
  }
  for (const [name, value] of Object.entries(stats?.seconds ?? {})) add(`seconds: ${name}`, value);
  $('stats').tBodies[0].replaceChildren(...rows);
}

function wireResultControls() {
  $('color').onchange = () => {
    const mode = $('color').value;
    viewer?.apply({ color: mode });
    // Saliency: a ramp from 0 to 1; the class histogram stays below it in every mode.
    $('ramp').hidden = !mode.startsWith('saliency');
    $('ramp-name').textContent = $('color').selectedOptions[0].textContent;
  };
  $('shading').onchange = () => viewer?.apply({ shading: $('shading').value });
  $('wireframe').onchange = () => viewer?.apply({ wireframe: $('wireframe').checked });
  $('reset-view').onclick = () => viewer?.resetView();
  $('cancel').onclick = async () => {
    if (!state.job) return;
    try {
      showProgress(await (await call(`/v1/jobs/${state.job.id}`, { method: 'DELETE' })).json());
    } catch (err) {
      problem(err.message);
    }
  };
}

// --- The jobs list: newest first, a page at a time, a picture of each result (preview.png,
// fetched with the key; an <img src> could not send it), fetched once per job.
function thumbnail(job) {
  const img = document.createElement('img');
  img.className = 'thumb';
  img.width = img.height = 48;
  img.alt = `picture of job ${job.id.slice(0, 8)}'s result`;
  if (!state.thumbs.has(job.id)) {
    state.thumbs.set(job.id, call(`/v1/jobs/${job.id}/preview.png?size=96`)
      .then(async (res) => URL.createObjectURL(await res.blob())).catch(() => ''));
  }
  state.thumbs.get(job.id).then((url) => {
    if (url) img.src = url;
  });
  return img;
}

function jobRow(job) {
  const tr = document.createElement('tr');
  tr.dataset.id = job.id;
  const cells = [new Date(job.created_at).toLocaleString(),
    job.state === 'running' ? `running ${Math.round(job.progress * 100)} %` : job.state,
    job.parameters.method, `${job.input.format}, ${kib(job.input.bytes)}`,
    job.statistics?.faces?.toLocaleString('en') ?? '', job.result ? `${job.result.format}, ${kib(job.result.bytes)}` : ''];
  const thumb = document.createElement('td');
  if (job.state === 'succeeded') thumb.append(thumbnail(job));
  tr.append(thumb);
  for (const text of cells) {
    const td = document.createElement('td');
    td.textContent = text;
    tr.append(td);
  }
  const open = document.createElement('button');
  open.type = 'button';
  open.textContent = 'Open';
  open.setAttribute('aria-label', `open job ${job.id}`);
  open.onclick = () => openJob(job);
  const td = document.createElement('td');
  td.append(open);
  tr.append(td);
  return tr;
}

async function refreshJobs(more = false) {
  try {
    const page = await getJson(`/v1/jobs?page_size=10${more && state.nextPage ? `&page_token=${state.nextPage}` : ''}`);
    const body = $('jobs').tBodies[0];
    if (more) body.append(...page.jobs.map(jobRow));
    else body.replaceChildren(...page.jobs.map(jobRow));
    state.nextPage = page.next_page_token ?? null;
    $('more').hidden = !state.nextPage;
  } catch (err) {
    notice(err.message);
  }
}

async function start() {
  $('api-key').value = apiKey.get();
  $('key-form').onsubmit = (e) => {
    e.preventDefault();
    apiKey.set($('api-key').value.trim());
    start();
  };
  try {
    state.info = await getJson('/v1/info');
  } catch (err) {
    notice(err.status === 401 ? `${err.message}: enter the server's API key above` : err.message);
    return;
  }
  notice(null);
  buildForm(state.info);
  await refreshJobs();
}

wireUpload();
wireResultControls();
$('refresh').onclick = () => refreshJobs();
$('more').onclick = () => refreshJobs(true);
start();
