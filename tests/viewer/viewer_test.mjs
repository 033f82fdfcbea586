// The viewer in a real browser: headless Chromium (Debian `chromium`) driven by playwright-core from
// viewer/node_modules. Simulates a scene with the CLI, writes the self-contained page, loads it, checks
// the legend against the regions JSON, clicks a region and reads its area, checks a screenshot shows
// several region colours, then does the same once through `planemap view`'s server.
//   node tests/viewer/viewer_test.mjs PATH/TO/planemap VIEWER_DIR [SCREENSHOT.png]
// Exit 0 all passed, 1 a failure, 77 skipped (no Chromium, or no viewer/node_modules).
import { spawn, spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync, copyFileSync, readdirSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [planemapArg, viewerArg, screenshotCopy] = process.argv.slice(2);
const planemap = planemapArg && resolve(planemapArg), viewerDir = viewerArg && resolve(viewerArg);
const chromiumPath = process.env.PLANEMAP_CHROMIUM || '/usr/bin/chromium';
const skip = (why) => { console.log(`viewer test skipped: ${why}`); process.exit(77); };
if (!planemap || !viewerDir) { console.error('usage: viewer_test.mjs PLANEMAP VIEWER_DIR [SCREENSHOT]'); process.exit(2); }
if (!existsSync(chromiumPath)) skip(`${chromiumPath} not found (Debian package chromium; scripts/install-deps.sh installs it)`);
if (!existsSync(join(viewerDir, 'node_modules', 'playwright-core'))) skip(`${viewerDir}/node_modules/playwright-core missing (npm ci in viewer/)`);
const { chromium } = createRequire(join(viewerDir, 'package.json'))('playwright-core');

let passed = 0, failed = 0;
function check(what, ok, detail = '') {
  if (ok) { passed++; console.log(`ok: ${what}`); } else { failed++; console.log(`FAIL: ${what}${detail ? ': ' + detail : ''}`); }
  return ok;
}
function cli(...args) {
  const run = spawnSync(planemap, args, { encoding: 'utf8' });
  if (run.status !== 0) throw new Error(`planemap ${args.join(' ')}: exit ${run.status}\n${run.stderr}`);
  return run.stdout;
}

const work = mkdtempSync(join(tmpdir(), 'planemap-viewer-'));
const browser = await chromium.launch({
  executablePath: chromiumPath,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
try {
  // A simulated scene, its regions and labels, as a user would make them.
  cli('--quiet', 'simulate', 'default', '--seed', '1', '-o', join(work, 'sim'));
  const scans = readdirSync(join(work, 'sim')).filter((f) => /^scan_\d+\.pcd$/.test(f)).map((f) => join(work, 'sim', f));
  cli('--quiet', 'regions', ...scans, '-o', join(work, 'regions.json'), '--labels-out', join(work, 'labels.bin'));
  const inputs = [join(work, 'regions.json'), ...scans, join(work, 'labels.bin')];
  const printed = cli('view', '--html', join(work, 'view.html'), ...inputs);
  check('view --html prints the file it wrote', printed.includes(join(work, 'view.html')), printed);
  const html = readFileSync(join(work, 'view.html'), 'utf8');
  check('the page is self-contained (no src= or fetch of other files)', !/<script[^>]+src=|<link[^>]+href=/i.test(html));
  const regions = JSON.parse(readFileSync(join(work, 'regions.json'), 'utf8')).regions;
  check('the scene has regions', regions.length >= 3, `${regions.length}`);

  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()}`));
  const requests = [];
  page.on('request', (r) => requests.push(r.url()));
  await page.goto(pathToFileURL(join(work, 'view.html')).href);
  await page.waitForFunction(() => window.planemapViewer && 'ready' in window.planemapViewer, null, { timeout: 90000 });
  check('the page loads without errors', await page.evaluate(() => window.planemapViewer.ready) && errors.length === 0,
    errors.join('; ') + (await page.evaluate(() => window.planemapViewer.error || '')));
  check('nothing is fetched', requests.every((u) => u.startsWith('file:') || u.startsWith('data:')), requests.join(' '));

  // The legend lists every region of the JSON.
  const rows = await page.locator('#legend .region-row').count();
  check('legend lists the JSON\'s regions', rows === regions.length, `${rows} rows, ${regions.length} regions`);

  // Click a region in the view (the largest one whose centre is not hidden by another) and read its area.
  await page.waitForFunction(() => window.planemapViewer.frames() > 0);
  const byArea = [...regions].sort((a, b) => b.area - a.area);
  let clicked = null;
  for (const region of byArea) {
    const point = await page.evaluate((key) => {
      const p = window.planemapViewer.screenPoint(key);
      return p && window.planemapViewer.pick(p.x, p.y) === key ? p : null;
    }, `0:${region.id}`);
    if (!point || point.x < 250 || point.x > 960) continue;  // not under the panels
    await page.mouse.move(point.x, point.y);
    await page.mouse.down();
    await page.mouse.up();
    clicked = region;
    break;
  }
  if (check('a region can be clicked in the view', clicked !== null)) {
    const area = await page.locator('#info-body [data-field=area]').textContent();
    const id = await page.locator('#info-body [data-field=id]').textContent();
    check('clicking a region shows its id', id.startsWith(`${clicked.id} `), id);
    check('clicking a region shows its area', area === `${clicked.area.toFixed(3)} m²`, `shown "${area}", JSON ${clicked.area}`);
    check('the clicked region is selected in the legend',
      (await page.locator('#legend .region-row.selected').getAttribute('data-id')) === String(clicked.id));
  }
  // Clicking in the legend selects too.
  const last = regions[regions.length - 1];
  await page.locator(`#legend .region-row[data-id="${last.id}"]`).click();
  check('clicking the legend shows the area', (await page.locator('#info-body [data-field=area]').textContent()) === `${last.area.toFixed(3)} m²`);

  // A screenshot that is not blank: pixels of several regions' colours.
  await page.mouse.move(5, 795);
  await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
  const shot = await page.screenshot({ path: join(work, 'viewer.png') });
  if (screenshotCopy) copyFileSync(join(work, 'viewer.png'), screenshotCopy);
  const colors = await page.evaluate(() => window.planemapViewer.viewer.regions.map((r) => r.rgb));
  const blank = await context.newPage();
  const counts = await blank.evaluate(async ({ png, colors }) => {
    const image = new Image();
    image.src = `data:image/png;base64,${png}`;
    await image.decode();
    const canvas = document.createElement('canvas');
    canvas.width = image.width; canvas.height = image.height;
    const context2d = canvas.getContext('2d');
    context2d.drawImage(image, 0, 0);
    const pixels = context2d.getImageData(0, 0, canvas.width, canvas.height).data;
    const counts = colors.map(() => 0);
    for (let i = 0; i < pixels.length; i += 4) {
      for (let k = 0; k < colors.length; ++k) {
        const c = colors[k];
        if (Math.abs(pixels[i] - c[0]) <= 3 && Math.abs(pixels[i + 1] - c[1]) <= 3 && Math.abs(pixels[i + 2] - c[2]) <= 3) { counts[k]++; break; }
      }
    }
    return counts;
  }, { png: shot.toString('base64'), colors });
  const shown = counts.filter((n) => n >= 50).length;
  check('the screenshot shows several region colours', shown >= 3, `pixel counts per region colour: ${counts.join(' ')}`);
  await context.close();

  // Server mode: the printed URL serves the page and the scene.
  const server = spawn(planemap, ['view', ...inputs], { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '', err = '';
  server.stderr.on('data', (d) => { err += d; });
  const exited = new Promise((resolve) => server.on('exit', (code, signal) => resolve({ code, signal })));
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no URL printed in 60 s: ${out} ${err}`)), 60000);
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) { clearTimeout(timer); resolve(m[0]); }
    });
    server.on('exit', () => reject(new Error(`planemap view exited: ${out} ${err}`)));
  });
  check('the server prints a loopback URL with its port', /^http:\/\/127\.0\.0\.1:\d+\/$/.test(url), url);
  const served = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  await served.goto(url);
  await served.waitForFunction(() => window.planemapViewer && 'ready' in window.planemapViewer, null, { timeout: 90000 });
  check('the served page loads its scene', await served.evaluate(() => window.planemapViewer.ready));
  check('the served legend lists the JSON\'s regions', (await served.locator('#legend .region-row').count()) === regions.length);
  await served.close();
  server.kill('SIGTERM');
  const { code } = await exited;
  check('the server stops cleanly on SIGTERM', code === 0 && out.includes('stopped'), `exit ${code}: ${out} ${err}`);
} catch (error) {
  failed++;
  console.log(`FAIL: ${error.stack || error}`);
} finally {
  await browser.close();
  rmSync(work, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
