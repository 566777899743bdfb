// CTest `wasm_page`: the example page in headless Debian chromium (playwright-core of
// src/viewer). alphaTab loads a Guitar Pro file (the corpus's; a repository fixture without the
// corpus), a scripted seek sequence moves its player and the hand follows: at each time the
// fingertips equal those of `frethand play -o OUT.csv` within 1e-4 m; played at half speed the
// hand follows the player's position; the canvas shows the hand; the console has no error. It prints
// the frame time of the WebAssembly synthesizer in chromium beside the native C ABI's
// (`frethand_c_example --time`, same tab, same passes) and writes a screenshot.
//   node page_test.mjs --frethand CLI --c-example EXE --npm DIR --tab TAB --fallback TAB --workdir DIR
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, rmSync } from 'node:fs';
import { basename, dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const viewer = join(here, '..', '..', '..', 'src', 'viewer');
const args = {};
for (let i = 2; i + 1 < process.argv.length; i += 2) args[process.argv[i].slice(2)] = process.argv[i + 1];
const chromiumPath = process.env.FRETHAND_CHROMIUM || '/usr/bin/chromium';
for (const [path, why] of [[chromiumPath, 'apt-get install chromium'],
  [join(viewer, 'node_modules', 'playwright-core'), 'npm ci in src/viewer'],
  [join(here, '..', 'node_modules', '@coderline', 'alphatab'), 'npm ci in examples/web']]) {
  if (!existsSync(path)) {
    console.log(`SKIPPED: ${path} is missing (${why})`);
    process.exit(77);
  }
}
const tab = existsSync(args.tab) ? args.tab : args.fallback;
if (tab !== args.tab) console.log(`${args.tab} is absent (no corpus): the page plays ${tab}`);

let failures = 0, passed = 0;
function check(ok, what) {
  ok ? ++passed : ++failures;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
}

rmSync(args.workdir, { recursive: true, force: true });
mkdirSync(args.workdir, { recursive: true });
const dist = join(args.workdir, 'dist');
execFileSync(process.execPath, [join(here, '..', 'build.mjs'), args.npm, dist], { stdio: 'inherit' });

// The native fingertips per frame (CSV columns after time and the 31 pose values), fretboard
// frame; the page reports the engine frame (z mirrored).
const csv = join(args.workdir, 'native.csv');
execFileSync(args.frethand, ['play', tab, '-o', csv], { stdio: ['ignore', 'ignore', 'inherit'] });
const native = readFileSync(csv, 'utf8').trim().split('\n').slice(1)
  .map((line) => line.split(',').slice(32, 44).map(Number).map((v, i) => (i % 3 === 2 ? -v : v)));

const { serve } = await import('../serve.mjs');
const { launch, canvasShot, drawnShare } = await import(join(viewer, 'browser.mjs'));
const server = await serve(dist, [tab]);
const browser = await launch();
const errors = [];
let wasm = null;
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  page.on('pageerror', (e) => errors.push(String(e)));
  const url = `http://127.0.0.1:${server.address().port}/?tab=/files/${encodeURIComponent(basename(tab))}`;
  await page.goto(url);
  await page.waitForFunction(() => window.frethandWeb?.ready, null, { timeout: 60000 });
  await page.evaluate(() => window.frethandWeb.ready);
  const fps = await page.evaluate(() => window.frethandWeb.state().fps);

  // Forward, back, forward again: the synthesizer steps on, or starts again for a seek back.
  const end = (native.length - 1) / fps;
  const times = [1.0, 0.4 * end, 0.5, 0.8 * end].map((t) => Math.min(t, end));
  let previous = -1;
  for (const t of times) {
    const s = await page.evaluate((x) => window.frethandWeb.seek(x), t);
    const k = Math.floor(s.time * fps + 1e-6);
    let worst = 0;
    for (let i = 0; i < 12; ++i) worst = Math.max(worst, Math.abs(s.fingertips[i] - native[k][i]));
    check(Math.abs(s.playerTime - t) < 1 / fps && s.frame === k && k !== previous,
      `seek to ${t.toFixed(2)} s: the player is at ${s.playerTime.toFixed(3)} s, the hand at frame ${k}`);
    check(worst <= 1e-4, `fingertips at frame ${k} within ${worst.toExponential(2)} m of the native CLI's`);
    previous = k;
  }

  // Played at half speed, the hand follows the player's position (within the quarter second it
  // runs on between the player's reports) and shows that frame of the native take.
  await page.evaluate(() => window.frethandWeb.seek(0));
  await page.evaluate(() => (window.frethandWeb.setSpeed(0.5), window.frethandWeb.score.api.play()));
  await page.waitForFunction(() => window.frethandWeb.state().playerTime > 0.2, null, { timeout: 60000 });
  const played = await page.evaluate(() => ({ ...window.frethandWeb.state(),
    alphaTabSpeed: window.frethandWeb.score.api.playbackSpeed }));
  await page.evaluate(() => window.frethandWeb.score.api.pause());
  let playedWorst = 0;
  for (let i = 0; i < 12; ++i) playedWorst = Math.max(playedWorst, Math.abs(played.fingertips[i] - native[played.frame][i]));
  check(played.frame > 0 && played.alphaTabSpeed === 0.5 && played.speed === 0.5 &&
    Math.abs(played.time - played.playerTime) <= 0.25 * 0.5 + 2 / fps && playedWorst <= 1e-4,
    `playing at 0.5x: the player at ${played.playerTime.toFixed(3)} s, the hand at ` +
    `${played.time.toFixed(3)} s (frame ${played.frame}, fingertips within ${playedWorst.toExponential(2)} m)`);

  // The canvas shows the hand and the guitar, not only the background.
  const seen = await page.evaluate(() => window.frethandWeb.seek(1.0));
  await canvasShot(page, 'hand', 'seen');
  const drawn = await drawnShare(page, 'seen');
  check(drawn > 0.05, `the canvas is drawn on (${(100 * drawn).toFixed(1)} % of its pixels, frame ${seen.frame})`);
  await page.screenshot({ path: join(args.workdir, 'web-example.png') });

  // The WebAssembly frame time (the page stops drawing while it is measured).
  wasm = await page.evaluate(() => window.frethandWeb.frameTime(5));
} finally {
  await browser.close();
  server.close();
}
// The native frame time with chromium closed, whose software WebGL would share the cores: the same
// tab, passes and median. Both printed; the goal is WebAssembly within 3x of native.
const nativeTime = execFileSync(args['c-example'], ['--time', tab], { encoding: 'utf8' });
const nativeUs = Number(/median ([\d.]+) us/.exec(nativeTime)[1]);
console.log(`frame time (neural Baseline + IK, ${wasm.frames} frames x ${wasm.passes} passes, median): ` +
  `WebAssembly in chromium ${wasm.microseconds.toFixed(1)} us, native (C ABI, default build) ` +
  `${nativeUs.toFixed(1)} us, ratio ${(wasm.microseconds / nativeUs).toFixed(2)}`);
check(wasm.microseconds > 0 && nativeUs > 0, 'both frame times measured');
check(errors.length === 0, `no console errors${errors.length ? `: ${errors.join(' | ')}` : ''}`);
console.log(`${passed} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
