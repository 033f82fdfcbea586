// Frame times of the viewer page with about a million points (issue 8, docs/BENCHMARKS.md "Viewer").
// Simulates 8 HDL-64E scans of the street (1.07 M points), maps them with `planemap city`, writes the
// self-contained page, loads it in headless Chromium and orbits the camera for a few seconds,
// rendering a frame per animation frame; prints the load time and the median / 95th percentile
// frame interval. With PLANEMAP_BENCH_SPLIT=1 it also orbits with the points hidden and with only
// the points shown (what the points cost).
//   node bench/viewer_frame_bench.mjs PATH/TO/planemap [VIEWER_DIR] [--gpu]
// Without --gpu the page renders with SwiftShader, Chromium's CPU implementation of WebGL (what a
// machine without a GPU has); with --gpu Chromium uses the machine's GPU.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readdirSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
const gpu = args.includes('--gpu');
const [planemapArg, viewerArg] = args.filter((a) => a !== '--gpu');
if (!planemapArg) { console.error('usage: viewer_frame_bench.mjs PLANEMAP [VIEWER_DIR] [--gpu]'); process.exit(2); }
const planemap = resolve(planemapArg);
const viewerDir = resolve(viewerArg || 'viewer');
const { chromium } = createRequire(join(viewerDir, 'package.json'))('playwright-core');

function cli(...a) {
  const run = spawnSync(planemap, a, { encoding: 'utf8' });
  if (run.status !== 0) throw new Error(`planemap ${a.join(' ')}: exit ${run.status}\n${run.stderr}`);
  return run.stdout;
}
const percentile = (values, q) => {
  const v = [...values].sort((a, b) => a - b);
  return v[Math.min(v.length - 1, Math.floor(q * v.length))];
};

const work = mkdtempSync(join(tmpdir(), 'planemap-viewer-bench-'));
try {
  cli('--quiet', 'simulate', 'street', '--sensor', 'velodyne', '--trajectory', '--num-scans', '8', '--step', '2', '-o', join(work, 'street'));
  const scans = readdirSync(join(work, 'street')).filter((f) => /^scan_\d+\.pcd$/.test(f)).map((f) => join(work, 'street', f));
  cli('--quiet', 'city', ...scans, '--poses', join(work, 'street', 'poses.txt'), '-o', join(work, 'city'), '--labels-out');
  const labels = readdirSync(join(work, 'city', 'labels')).map((f) => join(work, 'city', 'labels', f));
  cli('view', '--html', join(work, 'view.html'), join(work, 'city', 'regions.json'), join(work, 'city', 'city.obj'), ...scans, ...labels);

  const browser = await chromium.launch({
    executablePath: process.env.PLANEMAP_CHROMIUM || '/usr/bin/chromium',
    args: gpu ? ['--no-sandbox', '--ignore-gpu-blocklist', '--enable-gpu']
      : ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const start = Date.now();
  await page.goto(pathToFileURL(join(work, 'view.html')).href);
  await page.waitForFunction(() => window.planemapViewer && 'ready' in window.planemapViewer, null, { timeout: 300000 });
  await page.waitForFunction(() => window.planemapViewer.frames() > 0, null, { timeout: 300000 });
  const loadMs = Date.now() - start;
  const info = await page.evaluate(() => ({
    points: window.planemapViewer.viewer.clouds.reduce((n, c) => n + c.count, 0),
    renderer: (() => {
      const gl = window.planemapViewer.viewer.renderer.getContext();
      const ext = gl.getExtension('WEBGL_debug_renderer_info');
      return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    })(),
  }));
  // Orbit: the camera turns 1 degree per frame around the target through the controls, as a drag
  // does; each interval is from one animation frame to the next, the frame drawn in between.
  const orbit = () => page.evaluate(async ({ seconds }) => {
    const v = window.planemapViewer.viewer;
    const intervals = [], drawn = [];
    await new Promise((done) => {
      const t0 = performance.now();
      let last = t0;
      const step = (now) => {
        if (now !== t0) intervals.push(now - last);
        last = now;
        const offset = v.camera.position.clone().sub(v.controls.target);
        offset.applyAxisAngle(v.camera.up, Math.PI / 180);
        v.camera.position.copy(v.controls.target).add(offset);
        v.controls.update();
        v.renderer.render(v.scene, v.camera);
        drawn.push(v.renderer.info.render.points);
        if (now - t0 < seconds * 1000) requestAnimationFrame(step); else done();
      };
      requestAnimationFrame(step);
    });
    return { intervals, drawn };
  }, { seconds: 6 });
  const report = (what, { intervals, drawn }) => {
    const median = percentile(intervals, 0.5), p95 = percentile(intervals, 0.95);
    console.log(`${what}: ${intervals.length} frames, median ${median.toFixed(1)} ms (${(1000 / median).toFixed(1)} fps), ` +
      `95th percentile ${p95.toFixed(1)} ms; points drawn per frame (median) ${percentile(drawn, 0.5)}`);
  };
  console.log(`renderer: ${info.renderer}; ${info.points.toLocaleString('en')} points; page load to first frame ${loadMs} ms`);
  report('orbit', await orbit());
  if (process.env.PLANEMAP_BENCH_SPLIT) {
    await page.evaluate(() => { for (const c of window.planemapViewer.viewer.clouds) c.points.visible = false; });
    report('orbit, points hidden', await orbit());
    await page.evaluate(() => { const v = window.planemapViewer.viewer; v.scene.traverse((o) => { if (!o.isPoints && (o.isMesh || o.isLine)) o.visible = false; }); for (const c of v.clouds) c.points.visible = true; });
    report('orbit, only points', await orbit());
  }
  await browser.close();
} finally {
  rmSync(work, { recursive: true, force: true });
}
