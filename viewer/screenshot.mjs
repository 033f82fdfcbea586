// A screenshot of a viewer page in headless Chromium (for docs/images/viewer.png):
//   node viewer/screenshot.mjs demo/viewer.html docs/images/viewer.png [WIDTH HEIGHT] [--select ID]
import { chromium } from 'playwright-core';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
const selectAt = args.indexOf('--select');
const select = selectAt >= 0 ? args.splice(selectAt, 2)[1] : null;
const [page, out, width = '1400', height = '860'] = args;
if (!page || !out) { console.error('usage: screenshot.mjs PAGE.html OUT.png [WIDTH HEIGHT] [--select ID]'); process.exit(2); }
const browser = await chromium.launch({
  executablePath: process.env.PLANEMAP_CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
const tab = await browser.newPage({ viewport: { width: Number(width), height: Number(height) } });
await tab.goto(pathToFileURL(resolve(page)).href);
await tab.waitForFunction(() => window.planemapViewer && 'ready' in window.planemapViewer, null, { timeout: 120000 });
if (!(await tab.evaluate(() => window.planemapViewer.ready))) throw new Error(await tab.evaluate(() => window.planemapViewer.error));
if (select !== null) await tab.evaluate((key) => window.planemapViewer.select(key), `0:${select}`);
await tab.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
await tab.screenshot({ path: out });
await browser.close();
console.log(`wrote ${out}`);
