// The replay page in Debian's headless Chromium: it loads with no console error and no network
// request, seeking to the first contact puts the blade and the branch inside the viewport, and a
// screenshot is written.
//   node replay_page_test.mjs REPLAY_HTML SCREENSHOT_PNG [CHROMIUM]
import puppeteer from 'puppeteer-core';
import { existsSync } from 'node:fs';
import { pathToFileURL } from 'node:url';

const [html, screenshot, chromiumArg] = process.argv.slice(2);
if (!html || !screenshot) {
  console.error('usage: node replay_page_test.mjs REPLAY_HTML SCREENSHOT_PNG [CHROMIUM]');
  process.exit(2);
}
const chromium = chromiumArg || ['/usr/bin/chromium', '/usr/bin/chromium-browser'].find((p) => existsSync(p));
if (!chromium) {
  console.error('no Chromium (scripts/setup installs Debian\'s chromium)');
  process.exit(1);
}
const failures = [];
const fail = (m) => { failures.push(m); console.error('FAIL: ' + m); };

const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  // WebGL on the CPU: SwiftShader behind ANGLE (no GPU, no display).
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--window-size=1400,900'],
  defaultViewport: { width: 1400, height: 900 },
});
try {
  const page = await browser.newPage();
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  // The page must need nothing beyond itself: every request other than the file and data: URLs fails.
  await page.setRequestInterception(true);
  const url = pathToFileURL(html).href;
  const foreign = [];
  page.on('request', (r) => {
    const u = r.url();
    if (u === url || u.startsWith('data:') || u.startsWith('blob:')) r.continue();
    else { foreign.push(u); r.abort(); }
  });
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction('window.skyprune && window.skyprune.ready === true', { timeout: 60000 })
    .catch(() => fail('the page did not become ready within 60 s'));
  const pageErrors = await page.evaluate(() => (window.skyprune ? window.skyprune.errors : ['no window.skyprune']));
  for (const e of consoleErrors.concat(pageErrors)) fail('console: ' + e);
  const consoleCount = consoleErrors.length;
  for (const u of foreign) fail('network request: ' + u);
  const webgl = await page.evaluate(() => !!document.querySelector('#view canvas').getContext('webgl2'));
  const info = await page.evaluate(() => ({ duration: window.skyprune.duration, events: window.skyprune.events }));
  console.log(`page ready: ${info.duration.toFixed(3)} s, ${info.events.length} events, webgl2 ${webgl}`);
  const contact = info.events.find((e) => e.kind === 'contact');
  if (!contact) {
    fail('no contact event on the timeline');
  } else {
    await page.evaluate((t) => window.skyprune.seek(t), contact.t_s);
    const where = await page.evaluate(() => window.skyprune.bladeAndBranch());
    console.log('at contact ' + contact.t_s + ' s: ' + JSON.stringify(where));
    if (!where) fail('the blade is not shown at the contact');
    else {
      if (!where.blade.inside) fail('the blade is outside the viewport at the contact');
      if (!where.branch || !where.branch.inside) fail('the branch is outside the viewport at the contact');
      // At the contact the blade's rim touches the bark: the branch's nearest vertex lies within a
      // blade radius (75 mm) and a centimetre of margin (the mesh's facets) of the blade's centre.
      if (!(where.distance_m < 0.085)) fail(`blade centre to the branch ${where.distance_m} m at the contact (expected < 0.085)`);
    }
    // Pixels: the canvas is not one flat colour (WebGL drew the scene).
    const spread = await page.evaluate(() => {
      const c = document.querySelector('#view canvas');
      const g = document.createElement('canvas');
      g.width = 64; g.height = 64;
      const x = g.getContext('2d');
      x.drawImage(c, 0, 0, 64, 64);
      const d = x.getImageData(0, 0, 64, 64).data;
      const colours = new Set();
      for (let i = 0; i < d.length; i += 4) colours.add((d[i] >> 4) * 256 + (d[i + 1] >> 4) * 16 + (d[i + 2] >> 4));
      return colours.size;
    });
    if (spread < 8) fail(`the 3D view shows ${spread} colours: nothing drawn`);
  }
  await page.screenshot({ path: screenshot });
  console.log('screenshot: ' + screenshot);
  // Mid-cut (halfway from the contact to the separation), a second screenshot beside the first.
  const sep = info.events.find((e) => e.kind === 'snap' || e.kind === 'separation');
  if (contact && sep) {
    await page.evaluate((t) => window.skyprune.seek(t), 0.5 * (contact.t_s + sep.t_s));
    await page.screenshot({ path: screenshot.replace(/\.png$/, '') + '_midcut.png' });
    // Close up on the blade from the branch's far side and above: the kerf shows on the bark.
    await page.evaluate(() => window.skyprune.closeUp([0.25, -0.3, 0.2]));
    if (!(await page.evaluate(() => window.skyprune.kerfShown()))) fail('no kerf drawn mid-cut');
    await page.screenshot({ path: screenshot.replace(/\.png$/, '') + '_kerf.png' });
  }
  // Following the piece from 0.8 s after the separation (in the air or landing) to the end: it
  // stays in view.
  if (sep) {
    await page.evaluate(() => window.skyprune.setCamera('piece'));
    for (const dt of [0.8, 1.6, 3.0]) {
      const t = Math.min(info.duration, sep.t_s + dt);
      const where = await page.evaluate((tt) => { window.skyprune.seek(tt); return window.skyprune.pieceOnScreen(); }, t);
      if (!where || !where.inside) fail(`the followed piece is out of view at ${t} s: ${JSON.stringify(where)}`);
    }
    await page.screenshot({ path: screenshot.replace(/\.png$/, '') + '_piece.png' });
  }
  // The whole scene at the end: the tree, the pieces on the ground, the power line, the route.
  await page.evaluate(() => { window.skyprune.seek(window.skyprune.duration); window.skyprune.overview(); });
  await page.screenshot({ path: screenshot.replace(/\.png$/, '') + '_end.png' });
  const late = await page.evaluate(() => window.skyprune.errors);
  for (const e of late.slice(pageErrors.length)) fail('console: ' + e);
  for (const e of consoleErrors.slice(consoleCount)) fail('console: ' + e);
} finally {
  await browser.close();
}
if (failures.length) {
  console.error(`${failures.length} failure(s)`);
  process.exit(1);
}
console.log('replay page: ok');
