// The viewer in a real browser: Debian's chromium, headless, software WebGL (SwiftShader), driven
// by playwright-core through the page's own controls. On a small generated panel mesh (the
// pipeline's viewer.html, every layer) and a small machined-block cloud (`scanfit view`, splats):
// the page loads without a console error, the canvas shows the part, every layer toggles, a colour
// layer differs from the plain one, the stripe slider changes the stripes, and the reflection
// lines change when the camera turns, far more than the lit colours do.
//
//   node tests/viewer/viewer_test.mjs SCANFIT_BINARY WORK_DIR
// Exit 0 passed, 1 failed, 77 skipped (no chromium or no node_modules: ctest SKIP_RETURN_CODE).

import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, rmSync } from 'node:fs';
import path from 'node:path';

const k_skip = 77;
const [scanfit, work] = process.argv.slice(2);
if (!scanfit || !work) {
  console.error('usage: node viewer_test.mjs SCANFIT_BINARY WORK_DIR');
  process.exit(2);
}
const chromiumPath = process.env.SCANFIT_CHROMIUM || '/usr/bin/chromium';
if (!existsSync(chromiumPath)) {
  console.log(`SKIP: no chromium at ${chromiumPath} (scripts/install-deps installs Debian's chromium)`);
  process.exit(k_skip);
}
let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch {
  console.log('SKIP: no playwright-core in node_modules (scripts/install-deps runs npm ci)');
  process.exit(k_skip);
}

let failures = 0;
let checks = 0;
function check(condition, what) {
  ++checks;
  console.log(`${condition ? 'ok  ' : 'FAIL'} ${what}`);
  if (!condition) ++failures;
}

rmSync(work, { recursive: true, force: true });
mkdirSync(work, { recursive: true });
function run(...args) {
  execFileSync(scanfit, [...args, '--quiet'], { stdio: ['ignore', 'ignore', 'inherit'] });
}
const started = Date.now();
run('generate', 'panel', path.join(work, 'panel.ply'), '--mesh', '--n', '8000');
run('pipeline', path.join(work, 'panel.ply'), path.join(work, 'pipeline'));
run('generate', 'primitives', path.join(work, 'block.ply'), '--n', '12000');
run('analyze', path.join(work, 'block.ply'), path.join(work, 'block-analyzed.ply'));
run('view', path.join(work, 'block-analyzed.ply'), path.join(work, 'block.html'));
console.log(`scans and pages made in ${((Date.now() - started) / 1000).toFixed(1)} s`);

const browser = await chromium.launch({
  executablePath: chromiumPath,
  args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});

// The page's canvas, as RGBA bytes, and comparisons of two of them.
async function pixels(page) {
  const { width, height, rgba } = await page.evaluate(() => window.scanfitViewer.pixels());
  return { width, height, data: Buffer.from(rgba, 'base64') };
}
const background = [236, 238, 241];
function isPart(p, i) {
  return Math.abs(p.data[i] - background[0]) + Math.abs(p.data[i + 1] - background[1]) + Math.abs(p.data[i + 2] - background[2]) > 6;
}
function partShare(p) {
  let part = 0;
  for (let i = 0; i < p.data.length; i += 4) part += isPart(p, i);
  return part / (p.data.length / 4);
}
// The share of the pixels (of those showing the part in both, when `onPart`) that differ by more
// than `threshold` in some channel.
function changedShare(a, b, { onPart = false, threshold = 24 } = {}) {
  let changed = 0, counted = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    if (onPart && !(isPart(a, i) && isPart(b, i))) continue;
    ++counted;
    const d = Math.max(Math.abs(a.data[i] - b.data[i]), Math.abs(a.data[i + 1] - b.data[i + 1]), Math.abs(a.data[i + 2] - b.data[i + 2]));
    changed += d > threshold;
  }
  return counted ? changed / counted : 0;
}
const percent = (x) => `${(100 * x).toFixed(1)}%`;

async function open(file) {
  const page = await browser.newPage({ viewport: { width: 900, height: 600 } });
  const errors = [];
  page.on('console', (message) => message.type() === 'error' && errors.push(message.text()));
  page.on('pageerror', (error) => errors.push(error.message));
  const start = Date.now();
  await page.goto(`file://${path.resolve(file)}`);
  await page.waitForFunction(() => document.body.dataset.ready === 'true' || document.getElementById('message').textContent.startsWith('The'),
    null, { timeout: 60000 });
  const ready = await page.evaluate(() => document.body.dataset.ready === 'true');
  check(ready, `${path.basename(file)}: loads and draws (${Date.now() - start} ms)`);
  return { page, errors, ready };
}

async function setLayers(page, shown) {
  for (const box of await page.locator('#layers input').all()) {
    const name = await box.getAttribute('data-layer');
    if ((await box.isChecked()) !== shown.includes(name)) await box.click();
  }
}

async function turnCamera(page) {
  const canvas = await page.locator('canvas').boundingBox();
  const x = canvas.x + canvas.width / 2, y = canvas.y + canvas.height / 2;
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x + 40, y + 10, { steps: 4 });
  await page.mouse.up();
}

async function testPage(file, plainLayer, expectedLayers) {
  const { page, errors, ready } = await open(file);
  if (!ready) return;
  const names = await page.locator('#layers input').evaluateAll((boxes) => boxes.map((b) => b.dataset.layer));
  check(JSON.stringify(names) === JSON.stringify(expectedLayers), `${path.basename(file)}: layers ${names.join(', ')}`);

  const first = await pixels(page);
  check(partShare(first) > 0.08, `the canvas shows the part (${percent(partShare(first))} of the pixels)`);

  await setLayers(page, []);
  const none = await pixels(page);
  check(partShare(none) === 0, 'with no layer shown the canvas is empty');
  await setLayers(page, [plainLayer]);
  const plain = await pixels(page);
  for (const name of names) {
    await setLayers(page, [name]);
    const alone = await pixels(page);
    const shown = partShare(alone);
    const differs = changedShare(alone, plain, { onPart: true, threshold: 10 });
    const colour = name !== plainLayer && !['scan', 'smoothed scan', 'reconstruction'].includes(name);
    check(shown > 0.05 && (!colour || differs > 0.2),
      `layer ${name} toggles: ${percent(shown)} of the canvas` + (colour ? `, ${percent(differs)} of it coloured unlike ${plainLayer}` : ''));
  }

  await setLayers(page, [plainLayer]);
  const litBefore = await pixels(page);
  await turnCamera(page);
  const litAfter = await pixels(page);
  await page.locator('input[value=reflection]').check();
  const stripesAfter = await pixels(page);
  await page.locator('.views button', { hasText: 'iso' }).click();
  const stripesBefore = await pixels(page);
  const stripesMoved = changedShare(stripesBefore, stripesAfter, { onPart: true, threshold: 96 });
  const litMoved = changedShare(litBefore, litAfter, { onPart: true, threshold: 96 });
  check(changedShare(stripesBefore, litBefore, { onPart: true }) > 0.3, 'reflection lines replace the lit colours');
  check(stripesMoved > 0.1 && stripesMoved > 3 * litMoved,
    `turning the camera moves the stripes: ${percent(stripesMoved)} of the part's pixels change (lit colours: ${percent(litMoved)})`);
  await page.locator('#stripes').fill('12');
  const fewer = await pixels(page);
  check(changedShare(stripesBefore, fewer, { onPart: true, threshold: 96 }) > 0.1, 'the stripe count slider changes the stripes');
  await page.locator('#stripes').fill('40');
  await page.locator('#direction').fill('90');
  const turned = await pixels(page);
  check(changedShare(stripesBefore, turned, { onPart: true, threshold: 96 }) > 0.1, 'the direction slider turns the stripes');

  check(errors.length === 0, `no console error${errors.length ? `: ${errors.join(' | ')}` : ''}`);
  await page.close();
}

await testPage(path.join(work, 'pipeline', 'viewer.html'), 'smoothed scan',
  ['scan', 'smoothed scan', 'regions', 'curvature', 'deviation', 'surface model', 'reconstruction', 'CAD model']);
await testPage(path.join(work, 'block.html'), 'scan', ['scan', 'curvature']);
await browser.close();

console.log(`${checks - failures} passed, ${failures} failed (${((Date.now() - started) / 1000).toFixed(1)} s)`);
process.exit(failures ? 1 : 0);
