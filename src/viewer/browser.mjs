// Debian's chromium, headless, driven by playwright-core (never a downloaded browser): shared by
// render.mjs and the viewer test.
import { chromium } from 'playwright-core';
import { existsSync } from 'node:fs';

export const CHROMIUM = process.env.FRETHAND_CHROMIUM || '/usr/bin/chromium';
// Software WebGL (SwiftShader) under --disable-gpu; no network of chromium's own.
const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run'];

export function launch() {
  if (!existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} not found (apt-get install chromium)`);
  return chromium.launch({ executablePath: CHROMIUM, headless: true, args: FLAGS });
}

// Resolves when the page's viewer has loaded its takes; rejects with the viewer's own message.
export async function viewerReady(page) {
  await page.waitForFunction(() => window.frethandViewer?.ready, null, { timeout: 60000 });
  await page.evaluate(() => window.frethandViewer.ready);
}

// After a seek: let the page draw two animation frames, so the screenshot shows that time.
export function settle(page) {
  return page.evaluate(() => new Promise((done) =>
    requestAnimationFrame(() => requestAnimationFrame(() => done()))));
}

// The pixels of the WebGL canvas `id`, kept in the page under `name` so that only counts cross
// over (drawnShare, and the tests' own censuses of window.shots).
export function canvasShot(page, id, name) {
  return page.evaluate(([id, n]) => {
    const src = document.getElementById(id);
    const c = document.createElement('canvas');
    c.width = src.width, c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    (window.shots ||= {})[n] = g.getImageData(0, 0, c.width, c.height).data;
  }, [id, name]);
}

// Share of a shot's pixels that are not the viewer's background (0x1b1e24).
export function drawnShare(page, name) {
  return page.evaluate((n) => {
    const d = window.shots[n];
    let drawn = 0;
    for (let i = 0; i < d.length; i += 4)
      if (Math.abs(d[i] - 0x1b) + Math.abs(d[i + 1] - 0x1e) + Math.abs(d[i + 2] - 0x24) > 24) ++drawn;
    return drawn / (d.length / 4);
  }, name);
}
