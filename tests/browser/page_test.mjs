// node tests/browser/page_test.mjs BIN_DIR SOURCE_DIR OUT_DIR
// The page in a real browser (Debian's chromium, driven by puppeteer-core) against the real
// server on a free loopback port, with an API key: the key asked for, an upload followed to
// 100 %, the class legend equal to the job's statistics, colourings switched, the download equal
// to GET /result byte for byte, OFF/PLY/OBJ inputs and drc/gltf/Draco-glb results drawn whole, a
// long job cancelled, a refused upload's and a failed job's problem shown, a finished job reopened
// from the jobs list, the keyboard and a phone-width window; no console error and no failed
// request but the two refusals the test asks for. Screenshots go to OUT_DIR.
// Prints one line per check and "page: N passed, N failed"; exits 1 on a failure.
import puppeteer from 'puppeteer-core';
import { spawn } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { noisyCube, toObj, toOff, toPly } from './meshes.mjs';

const [binDir, sourceDir, outDir] = process.argv.slice(2);
const KEY = 'page-test-key-0123456789';
let passed = 0, failed = 0;
const check = (ok, what, detail = '') => {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}${!ok && detail ? `: ${detail}` : ''}`);
  ok ? passed++ : failed++;
  return ok;
};

const work = mkdtempSync(join(tmpdir(), 'meshdenoise_page_'));
mkdirSync(outDir, { recursive: true });
const downloads = join(work, 'downloads');
mkdirSync(downloads);

// The server on a free port (it prints the one it bound), with an API key, one worker.
function startServer() {
  const server = spawn(join(binDir, 'meshdenoise-server'),
    ['--port', '0', '--data-dir', join(work, 'data'), '--api-key', KEY, '--workers', '1'], { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`the server did not start:\n${log}`)), 20000);
    const read = (chunk) => {
      log += chunk;
      const m = /listening on http:\/\/127\.0\.0\.1:(\d+)/.exec(log);
      if (m) {
        clearTimeout(timer);
        resolve({ server, base: `http://127.0.0.1:${m[1]}`, log: () => log });
      }
    };
    server.stdout.on('data', read);
    server.stderr.on('data', read);
    server.on('exit', (code) => reject(new Error(`the server exited (${code}):\n${log}`)));
  });
}

const api = (base, path, options = {}) => fetch(base + path, { ...options, headers: { 'X-API-Key': KEY, ...options.headers } });

async function waitFor(page, what, fn, arg, timeout = 120000) {
  try {
    await page.waitForFunction(fn, { timeout, polling: 100 }, arg);
    return true;
  } catch {
    return check(false, what, 'timed out');
  }
}

// Files for the test: the FanDisk of ../shared when it is there, else a noisy cube; a long job; a bad file.
function meshes() {
  const fandisk = join(sourceDir, '../shared/data/corpus/fandisk/noisy_gauss_s0.20.glb');
  const cube = join(work, 'cube.off'), long = join(work, 'long_cube.off'), bad = join(work, 'bad.glb');
  const notGlb = join(work, 'not_a_mesh.glb');
  writeFileSync(notGlb, 'hello, this is not a mesh');
  const small = noisyCube(24, 0.15);
  writeFileSync(cube, toOff(small));
  writeFileSync(join(work, 'cube.ply'), toPly(small));
  writeFileSync(join(work, 'cube.obj'), toObj(small));
  writeFileSync(long, toOff(noisyCube(90, 0.15, 7)));
  writeFileSync(bad, Buffer.concat([Buffer.from('glTF'), Buffer.from([2, 0, 0, 0, 64, 0, 0, 0]), Buffer.alloc(52, 7)]));
  if (!existsSync(fandisk)) console.log('note: ../shared is absent: the first upload is a generated noisy cube instead of the FanDisk');
  return { first: existsSync(fandisk) ? fandisk : cube, cube, ply: join(work, 'cube.ply'), obj: join(work, 'cube.obj'), long, bad, notGlb };
}

async function upload(page, file, iterations) {
  const [chooser] = await Promise.all([page.waitForFileChooser(), page.click('label[for=file]')]);
  await chooser.accept([file]);
  await page.waitForFunction(() => !document.getElementById('submit').disabled);
  if (iterations !== undefined) {
    await page.$eval('#param-iterations', (e, v) => { e.value = v; }, String(iterations));
  }
  await page.click('#submit');
}

async function run() {
  const files = meshes();
  const { server, base, log } = await startServer();
  const browser = await puppeteer.launch({
    executablePath: '/usr/bin/chromium', headless: true,
    args: ['--no-sandbox', '--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
      '--disable-background-networking', '--disable-component-update', '--no-first-run'],
  });
  const problems = [];
  // The two refusals asked for: /v1/info before the key is given, the bad file's upload.
  let expectedRefusals = [/\/v1\/info$/, /\/v1\/jobs\?/];
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1280, height: 800 });
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    page.on('console', (m) => {
      if (m.type() !== 'error') return;
      const url = m.location()?.url ?? '';
      if (m.text().startsWith('Failed to load resource') && expectedRefusals.some((r) => r.test(url))) return;
      problems.push(`console error: ${m.text()} (${url})`);
    });
    page.on('requestfailed', (r) => {
      // Following another job aborts the event stream of the one before: that is the page's doing.
      if (r.failure()?.errorText === 'net::ERR_ABORTED' && r.url().endsWith('/events')) return;
      problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`);
    });
    page.on('response', (r) => {
      if (r.status() >= 400 && !expectedRefusals.some((e) => e.test(r.url()))) problems.push(`HTTP ${r.status()} ${r.url()}`);
    });
    const cdp = await page.createCDPSession();
    await cdp.send('Browser.setDownloadBehavior', { behavior: 'allow', downloadPath: downloads });

    // 1. The key: asked for, then used for every request.
    await page.goto(base + '/', { waitUntil: 'load' });
    await waitFor(page, 'the page asks for the API key', () => !document.getElementById('notice').hidden &&
      document.getElementById('notice').textContent.includes('API key'));
    expectedRefusals = expectedRefusals.slice(1);  // from here on, /v1/info must succeed
    await page.type('#api-key', KEY);
    await page.click('#key-form button');
    await waitFor(page, 'the method form', () => document.querySelectorAll('#method option').length > 0);
    const info = await (await api(base, '/v1/info')).json();
    const options = await page.$$eval('#method option', (o) => o.map((e) => e.value));
    check(JSON.stringify(options) === JSON.stringify(info.methods.map((m) => m.name)), 'the form lists every method of /v1/info', options.join());
    const fields = await page.$$eval('#method-params input', (i) => i.map((e) => e.name).sort());
    const method = info.methods.find((m) => m.default) ?? info.methods[0];
    check(JSON.stringify(fields) === JSON.stringify(Object.keys(method.parameters).sort()), 'one field per parameter of the default method', fields.join());

    // 2. An upload followed to the end; the legend's classes are the job's statistics.
    await upload(page, files.first);
    await waitFor(page, 'the result is shown', () => document.body.dataset.view === 'ready');
    const id = await page.$eval('#job-id', (e) => e.textContent);
    const job = await (await api(base, `/v1/jobs/${id}`)).json();
    check(job.state === 'succeeded', 'the job succeeded', job.state);
    check(await page.$eval('#progress', (e) => e.value) === 1, 'the progress bar reached 100 %');
    check(await page.$eval('#progress-text', (e) => e.textContent) === '100 %', 'the progress text says 100 %');
    const legend = await page.$$eval('#legend li', (l) => Object.fromEntries(l.map((e) => [e.dataset.class, Number(e.dataset.count)])));
    for (const c of ['surface', 'crease', 'corner'])
      check(legend[c] === job.statistics[c], `the legend's ${c} count is the job's`, `${legend[c]} against ${job.statistics[c]}`);
    check(legend.crease > 0 && legend.corner > 0, 'the mesh has creases and corners to colour', JSON.stringify(legend));
    const statsText = await page.$eval('#stats', (e) => e.textContent);
    check(statsText.includes(String(job.statistics.faces)), 'the statistics table shows the face count');
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.screenshot({ path: join(outDir, 'page.png') });

    // 3. Colourings, shading and wireframe switch without an error.
    for (const [select, value] of [['#color', 'saliency1'], ['#color', 'plain'], ['#shading', 'smooth'], ['#color', 'class'], ['#shading', 'flat']])
      await page.select(select, value);
    await page.click('#wireframe');
    await page.click('#wireframe');
    await page.click('#reset-view');
    await page.select('#color', 'saliency1');
    check(await page.$eval('#ramp', (e) => getComputedStyle(e).display !== 'none'), 'saliency colours show their 0-1 ramp');
    await page.screenshot({ path: join(outDir, 'page_saliency.png') });
    await page.select('#color', 'class');

    // 4. The download is GET /result, byte for byte.
    await page.click('#download');
    const expected = Buffer.from(await (await api(base, `/v1/jobs/${id}/result`)).arrayBuffer());
    let downloaded = null;
    for (let i = 0; i < 100 && !downloaded; ++i) {
      const done = readdirSync(downloads).filter((f) => !f.endsWith('.crdownload'));
      if (done.length) downloaded = readFileSync(join(downloads, done[0]));
      else await new Promise((r) => setTimeout(r, 100));
    }
    check(downloaded !== null && expected.equals(downloaded), 'the download equals GET /result', downloaded ? `${downloaded.length} bytes against ${expected.length}` : 'no file');

    // 5. Every input format shown as the input, every output format as the result, with the
    //    classes of its own statistics.
    for (const [file, output] of [[files.cube, 'drc'], [files.ply, 'gltf'], [files.obj, 'glb'], [files.cube, 'glb&draco']]) {
      await page.evaluate(() => { document.body.dataset.view = ''; });
      await page.select('#output', output.split('&')[0]);
      await page.$eval('#draco', (e, on) => { e.checked = on; }, output.includes('draco'));
      await upload(page, file);
      if (!(await waitFor(page, `${file} to ${output}: shown`, () => document.body.dataset.view === 'ready'))) continue;
      const job = await (await api(base, `/v1/jobs/${await page.$eval('#job-id', (e) => e.textContent)}`)).json();
      const shown = await page.$$eval('#legend li', (l) => Object.fromEntries(l.map((e) => [e.dataset.class, Number(e.dataset.count)])));
      const triangles = await page.$$eval('canvas', (c) => c.map((e) => Number(e.dataset.triangles)));
      check(['surface', 'crease', 'corner'].every((c) => shown[c] === job.statistics[c]),
        `${file.split('/').pop()} to ${output}: the classes shown are the job's`, `${JSON.stringify(shown)} against ${JSON.stringify(job.statistics)}`);
      check(triangles[0] === job.statistics.faces && triangles[1] === job.statistics.faces,
        `${file.split('/').pop()} to ${output}: input and result drawn whole`, `${triangles} against ${job.statistics.faces} faces`);
    }
    await page.select('#output', '');
    await page.$eval('#draco', (e) => { e.checked = false; });

    // 6. A long job, and one dropped on the page behind it (one worker): the second shows its
    //    place in the queue and is cancelled from there, then the long one while it runs. ntf,
    //    picked from the menu, runs every iteration asked for (the default stops by itself).
    await page.select('#method', 'ntf');
    await waitFor(page, 'the form shows ntf\'s parameters', () => document.getElementById('param-tensor_iterations') !== null);
    await upload(page, files.long, 1000);
    await waitFor(page, 'the long job runs', () => document.body.dataset.job === 'running');
    const longId = await page.$eval('#job-id', (e) => e.textContent);
    await page.evaluate((text) => {
      const drop = new DataTransfer();
      drop.items.add(new File([text], 'dropped.off'));
      document.getElementById('drop').dispatchEvent(new DragEvent('drop', { dataTransfer: drop, bubbles: true }));
    }, readFileSync(files.cube, 'utf8'));
    await waitFor(page, 'a dropped file is taken', () => document.getElementById('file-name').textContent.startsWith('dropped.off'));
    await page.$eval('#param-iterations', (e) => { e.value = '40'; });
    await page.click('#submit');
    await waitFor(page, 'the job behind it shows its place', () => /^queued, 1 in line$/.test(document.getElementById('job-state').textContent));
    await page.click('#cancel');
    await waitFor(page, 'the queued job is cancelled', () => document.body.dataset.job === 'cancelled', undefined, 30000);
    await page.$eval(`#jobs tr[data-id="${longId}"] button`, (b) => b.click());
    await waitFor(page, 'the long job reopened runs', () => document.body.dataset.job === 'running');
    await page.click('#cancel');
    await waitFor(page, 'the long job is cancelled', () => document.body.dataset.job === 'cancelled', undefined, 30000);

    // 7. Bad files: one refused at upload (not glTF at all), one that starts as GLB and fails in
    //    the worker; the page shows each problem's detail.
    await upload(page, files.notGlb);
    await waitFor(page, 'the refused upload\'s problem is shown', () => !document.getElementById('problem').hidden, undefined, 30000);
    const refused = await api(base, '/v1/jobs?format=glb', { method: 'POST', body: readFileSync(files.notGlb),
      headers: { 'Content-Type': 'application/octet-stream' } });
    const refusal = refused.ok ? '(accepted)' : (await refused.json()).detail;
    const shownRefusal = await page.$eval('#problem', (e) => e.textContent);
    check(shownRefusal === refusal, 'the page shows the refusal\'s detail', `"${shownRefusal}" against "${refusal}"`);
    await upload(page, files.bad);
    await waitFor(page, 'the failed job\'s problem is shown', () => document.body.dataset.job === 'failed', undefined, 30000);
    const failedJob = await (await api(base, `/v1/jobs/${await page.$eval('#job-id', (e) => e.textContent)}`)).json();
    const shown = await page.$eval('#problem', (e) => e.textContent);
    check(shown === failedJob.error?.detail, 'the page shows the failed job\'s detail', `"${shown}" against "${failedJob.error?.detail}"`);

    // 8. The jobs list reopens a finished job: with its input while this page has it, and
    //    after a reload (the key kept for the tab) with its result only.
    for (const reload of [false, true]) {
      if (reload) {
        await page.reload({ waitUntil: 'load' });
        await waitFor(page, 'the form after a reload', () => document.querySelectorAll('#method option').length > 0);
      }
      await page.click('#refresh');
      await waitFor(page, 'the jobs list shows the job', (jobId) => document.querySelector(`#jobs tr[data-id="${jobId}"]`) !== null, id);
      await waitFor(page, 'the jobs list shows a picture of each result', () => [...document.querySelectorAll('#jobs tr')]
        .filter((tr) => tr.cells[2]?.textContent === 'succeeded').every((tr) => tr.querySelector('img.thumb')?.naturalWidth === 96));
      await page.evaluate(() => { document.body.dataset.view = ''; });
      await page.$eval(`#jobs tr[data-id="${id}"] button`, (b) => b.click());  // the list may be redrawn meanwhile
      await waitFor(page, 'a reopened job shows its result', () => document.body.dataset.view === 'ready');
      check(await page.$eval('#ramp', (e) => e.hidden && getComputedStyle(e).display === 'none') ===
        !(await page.$eval('#color', (e) => e.value.startsWith('saliency'))), 'the saliency ramp is shown only with saliency colours');
      check(await page.$eval('#input-missing', (e) => e.hidden) !== reload,
        reload ? 'after a reload, a reopened job says where its input is' : 'a reopened job shows the input sent from this page');
    }

    // 9. The keyboard opens the file picker from the drop zone.
    await page.focus('#drop');
    const [chooser] = await Promise.all([page.waitForFileChooser({ timeout: 5000 }), page.keyboard.press('Enter')]);
    check(Boolean(chooser), 'Enter on the drop zone opens the file picker');
    await chooser.cancel();

    // 10. A phone-width window: nothing wider than the screen.
    await page.setViewport({ width: 390, height: 844 });
    await new Promise((r) => setTimeout(r, 300));
    const width = await page.evaluate(() => document.documentElement.scrollWidth);
    const wide = await page.evaluate(() => [...document.querySelectorAll('body *')]
      .filter((e) => e.getBoundingClientRect().right > 391 && !e.closest('.table-scroll'))
      .slice(0, 5).map((e) => `${e.tagName.toLowerCase()}#${e.id}.${e.className} ${Math.round(e.getBoundingClientRect().right)} px`));
    check(width <= 390, 'readable at phone width (no sideways scrolling)', `${width} px: ${wide.join(', ')}`);
    await page.screenshot({ path: join(outDir, 'page_phone.png'), fullPage: true });
  } finally {
    await browser.close();
    server.kill('SIGTERM');
  }
  check(problems.length === 0, 'no console error and no failed request', problems.join('\n  '));
  if (failed) console.log(`--- server log ---\n${log()}`);
}

try {
  await run();
} catch (e) {
  check(false, 'the test ran to its end', e.stack);
}
rmSync(work, { recursive: true, force: true });
console.log(`page: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
