// Measures a viewer page in Debian's chromium, headless, with software WebGL (SwiftShader), as the
// browser test runs it: the page's size, its load time (navigation to the first frame drawn) and
// the frame rate while the camera turns, with the layers given shown.
//
//   node bench/viewer_bench.mjs PAGE.html [--layers "smoothed scan,reconstruction"] [--reflection]
//        [--seconds 10] [--size 1280x800] [--screenshot OUT.png]

import { statSync } from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';

const [page_path, ...args] = process.argv.slice(2);
const option = (name, fallback) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
if (!page_path || page_path.startsWith('--')) {
  console.error('usage: node bench/viewer_bench.mjs PAGE.html [--layers a,b] [--reflection] [--seconds S] [--size WxH] [--screenshot OUT.png]');
  process.exit(2);
}
const [width, height] = option('--size', '1280x800').split('x').map(Number);
const seconds = Number(option('--seconds', '10'));

const browser = await chromium.launch({
  executablePath: process.env.SCANFIT_CHROMIUM || '/usr/bin/chromium',
  args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const page = await browser.newPage({ viewport: { width, height } });
page.on('pageerror', (error) => console.error('page error:', error.message));
const start = Date.now();
await page.goto(`file://${path.resolve(page_path)}`);
await page.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 600000 });
const wall = Date.now() - start;
const inPage = await page.evaluate(() => window.scanfitViewer.loadMilliseconds);
console.log(`${page_path}: ${(statSync(page_path).size / 1e6).toFixed(1)} MB; first frame ${(inPage / 1000).toFixed(2)} s after navigation (${(wall / 1000).toFixed(2)} s from goto)`);

const layers = option('--layers', null);
if (layers) {
  const shown = layers.split(',');
  for (const box of await page.locator('#layers input').all()) {
    if ((await box.isChecked()) !== shown.includes(await box.getAttribute('data-layer'))) await box.click();
  }
}
if (args.includes('--reflection')) await page.locator('input[value=reflection]').check();
const drawn = await page.evaluate(() => document.getElementById('info').textContent);
const result = await page.evaluate((ms) => window.scanfitViewer.frameRate(ms), seconds * 1000);
const canvas = await page.locator('canvas').boundingBox();
console.log(`${drawn}; layers shown: ${layers ?? '(as the page opens)'}${args.includes('--reflection') ? ', reflection lines' : ''}`);
console.log(`turning: ${result.frames} frames in ${result.seconds.toFixed(1)} s = ${result.fps.toFixed(2)} frames/s at ${canvas.width} x ${canvas.height} px`);
if (option('--screenshot', null)) await page.screenshot({ path: option('--screenshot') });
await browser.close();
