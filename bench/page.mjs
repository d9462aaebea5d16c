// node bench/page.mjs BIN_DIR [N]: the page with a large result, in Debian's chromium.
// A noisy cube of 12 N^2 triangles (N = 400: 1.92 M) is made here, turned into a glb by the
// server (iterations=0), then dropped on the page and denoised (ntf, 5 iterations). Prints the
// page's own times (download, parse, colouring and class counts), the frames of 20 orbit drags
// and of a colour switch, and the page's JS heap (typed arrays live outside it). WebGL here is software
// (SwiftShader: no GPU on this machine), so frame times are an upper bound of what a GPU gives;
// download, parse and colouring are the page's CPU work wherever it runs.
import puppeteer from 'puppeteer-core';
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { noisyCube, toOff } from '../tests/browser/meshes.mjs';

const [binDir, sideArg] = process.argv.slice(2);
const side = Number(sideArg ?? 400);
const work = mkdtempSync(join(tmpdir(), 'meshdenoise_page_bench_'));

function startServer() {
  const server = spawn(join(binDir, 'meshdenoise-server'), ['--port', '0', '--data-dir', join(work, 'data'), '--workers', '1',
    '--threads-per-job', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
  return new Promise((resolve, reject) => {
    let log = '';
    const read = (chunk) => {
      log += chunk;
      const m = /listening on http:\/\/127\.0\.0\.1:(\d+)/.exec(log);
      if (m) resolve({ server, base: `http://127.0.0.1:${m[1]}` });
    };
    server.stdout.on('data', read);
    server.stderr.on('data', read);
    server.on('exit', (code) => reject(new Error(`the server exited (${code}):\n${log}`)));
  });
}

async function finished(base, id) {
  for (;;) {
    const job = await (await fetch(`${base}/v1/jobs/${id}`)).json();
    if (!['queued', 'running'].includes(job.state)) return job;
    await new Promise((r) => setTimeout(r, 200));
  }
}

const { server, base } = await startServer();
const browser = await puppeteer.launch({
  executablePath: '/usr/bin/chromium', headless: true, protocolTimeout: 600000,
  args: ['--no-sandbox', '--use-gl=angle', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-first-run'],
});
try {
  // The glb to drop: the cube through the server without denoising.
  const converted = await (await fetch(`${base}/v1/jobs?format=off&iterations=0`, { method: 'POST', body: toOff(noisyCube(side, 0.15)) })).json();
  const glb = join(work, 'cube.glb');
  const job0 = await finished(base, converted.id);
  writeFileSync(glb, Buffer.from(await (await fetch(`${base}${job0.links.result}`)).arrayBuffer()));
  console.log(`mesh: ${job0.statistics.faces.toLocaleString('en')} triangles, ${job0.statistics.vertices.toLocaleString('en')} vertices, glb ${(job0.result.bytes / 2 ** 20).toFixed(1)} MiB`);

  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 800 });
  await page.goto(`${base}/`, { waitUntil: 'load' });
  await page.waitForFunction(() => document.querySelectorAll('#method option').length > 0);
  const [chooser] = await Promise.all([page.waitForFileChooser(), page.click('label[for=file]')]);
  await chooser.accept([glb]);
  await page.waitForFunction(() => !document.getElementById('submit').disabled, { timeout: 600000 });
  await page.$eval('#param-iterations', (e) => { e.value = '5'; });
  await page.click('#submit');
  await page.waitForFunction(() => document.body.dataset.view === 'ready' && Number(document.body.dataset.frames) > 0, { timeout: 600000, polling: 50 });
  const timing = JSON.parse(await page.evaluate(() => document.body.dataset.timing));
  // (The page's own clock: a poll from here would wait for its busy main thread.)
  console.log(`the page, once the job succeeded: download ${timing.download_ms.toFixed(0)} ms, input view ` +
    `(the two WebGL views made on the first result, the input parsed) ${timing.input_ms.toFixed(0)} ms, ` +
    `result parse ${timing.parse_ms.toFixed(0)} ms, colouring and class counts ${timing.colour_ms.toFixed(0)} ms`);

  // Orbit: 20 drags on the result view, each waited for until its frame is drawn.
  const box = await (await page.$('#view-result')).boundingBox();
  const frame = async (act) => {
    const before = Number(await page.evaluate(() => document.body.dataset.frames));
    const t = Date.now();
    await act();
    await page.waitForFunction((n) => Number(document.body.dataset.frames) > n, { timeout: 600000, polling: 'raf' }, before);
    return Date.now() - t;
  };
  const orbit = [];
  for (let i = 0; i < 20; ++i) {
    orbit.push(await frame(async () => {
      await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
      await page.mouse.down();
      await page.mouse.move(box.x + box.width / 2 + 15, box.y + box.height / 2 + 5);
      await page.mouse.up();
    }));
  }
  orbit.sort((a, b) => a - b);
  const recolour = await frame(() => page.select('#color', 'saliency1'));
  const cdp = await page.createCDPSession();
  await cdp.send('Performance.enable');
  const metrics = Object.fromEntries((await cdp.send('Performance.getMetrics')).metrics.map((m) => [m.name, m.value]));
  console.log(`orbit frames (both views, ${await page.evaluate(() => document.getElementById('view-result').dataset.triangles)} triangles each): median ${orbit[10]} ms, worst ${orbit[19]} ms`);
  console.log(`colour switch to saliency, drawn: ${recolour} ms`);
  if (metrics.JSHeapUsedSize) console.log(`page JS heap: ${(metrics.JSHeapUsedSize / 2 ** 20).toFixed(0)} MiB`);
} finally {
  await browser.close();
  server.kill('SIGTERM');
  rmSync(work, { recursive: true, force: true });
}
