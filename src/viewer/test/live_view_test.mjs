// CTest `viewer_live`: `frethand live --view` draws the frames in the browser as they are
// computed. The G major scale's notes go to its standard input, half of them first: headless
// Debian chromium (playwright-core) opens the printed URL and must receive frames while the
// input is still open, then every frame once it ends; the hands drawn at the last frame must be
// the streamed poses (the index fingertip joints of both hands and the picking hand's wrist, in
// the neck's frame, where the CSV of the same run puts them, mirrored to the engine frame:
// docs/skeleton.md), the plectrum in the scene, the canvas not blank, and the stream's goals the
// CSV's. Exit 77 (skipped) when chromium or node_modules are missing.
//   node live_view_test.mjs --frethand BIN --root SOURCE_DIR
import { spawn, execFileSync } from 'node:child_process';
import { join } from 'node:path';
import { testArgs, requireBrowser } from './harness.mjs';

const args = testArgs();
requireBrowser();
const { launch, canvasShot, drawnShare } = await import('../browser.mjs');

let failures = 0;
function check(ok, what) {
  if (!ok) ++failures;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
}
const waitFor = async (what, test, seconds = 60) => {
  for (const end = Date.now() + seconds * 1000; Date.now() < end; await new Promise((r) => setTimeout(r, 100)))
    if (await test()) return true;
  check(false, `in ${seconds} s: ${what}`);
  return false;
};

const tab = join(args.root, 'examples', 'tabs', 'scales', 'G_major.musicxml');
const notes = JSON.parse(execFileSync(args.frethand, ['notes', tab, '--json'], { encoding: 'utf8' })).notes;
const lines = notes.map((n) => `${n.onset} ${n.string} ${n.fret} ${n.duration}\n`);
const live = spawn(args.frethand, ['live', '--view', '--port', '0'], { stdio: ['pipe', 'pipe', 'pipe'] });
let csv = '', log = '';
live.stdout.on('data', (d) => (csv += d));
live.stderr.on('data', (d) => (log += d));
const exited = new Promise((resolve) => live.on('exit', (code, signal) => resolve({ code, signal })));
live.stdin.write(lines.slice(0, lines.length / 2).join(''));
if (!(await waitFor('the viewer URL on standard error', () => /viewer at http:\/\/\S+/.test(log), 30))) {
  console.log(log);
  process.exit(1);
}
const url = /viewer at (http:\/\/\S+)/.exec(log)[1];
console.log(`frethand live: ${url}`);

const browser = await launch();
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url);
  const state = () => page.evaluate(() => window.frethandViewer?.live?.());
  await waitFor('frames while the input is still open', async () => (await state())?.frames > 0);
  const before = await state();
  check(before.frames > 0 && !/all \d+ frames out/.test(log),
    `${before.frames} frames drawn before the input ended (last at ${before.time} s)`);
  live.stdin.end(lines.slice(lines.length / 2).join(''));
  await waitFor('every frame out', () => /all \d+ frames out/.test(log), 120);
  const rows = csv.trim().split('\n');
  const header = rows[0].split(',');
  const last = rows[rows.length - 1].split(',').map(Number);
  const column = (name) => last[header.indexOf(name)];
  await waitFor('the last frame drawn', async () => Math.abs((await state()).time - column('time')) < 1e-6, 30);
  const after = await state();
  check(after.frames >= rows.length - 1 - 512,
    `${after.frames} frames streamed of ${rows.length - 1} (the first ones may have left the stream's 512)`);
  const tip = await page.evaluate(() => window.frethandViewer.joint('index_tip'));
  const want = [column('index_tip_x'), column('index_tip_y'), -column('index_tip_z')];
  const error = Math.hypot(...tip.map((v, i) => v - want[i]));
  check(error < 1e-5, `index fingertip drawn where the CSV has it: ${error * 1e3} mm apart`);
  // The picking hand: its pads (fretboard frame in the CSV) and its wrist (the picking frame,
  // which is the engine frame already).
  const rightTip = await page.evaluate(() => window.frethandViewer.joint('index_tip_r'));
  const wantRight = [column('r_index_tip_x'), column('r_index_tip_y'), -column('r_index_tip_z')];
  const rightWrist = await page.evaluate(() => window.frethandViewer.joint('wrist_r'));
  const wantWrist = [column('r_wrist_x'), column('r_wrist_y'), column('r_wrist_z')];
  const rightError = Math.max(Math.hypot(...rightTip.map((v, i) => v - wantRight[i])),
    Math.hypot(...rightWrist.map((v, i) => v - wantWrist[i])));
  const plectrum = await page.evaluate(() => window.frethandViewer.joint('plectrum'));
  check(rightError < 1e-5 && plectrum.every(Number.isFinite),
    `picking hand drawn where the CSV has it: ${rightError * 1e3} mm apart; plectrum at ${plectrum}`);
  // Every frame's goals as the CSV has them at that time.
  const byTime = new Map(rows.slice(1).map((r) => r.split(',')).map((r) =>
    [Number(r[header.indexOf('time')]).toFixed(6), [1, 2, 3, 4, 5, 6].map((s) => Number(r[header.indexOf(`goal_s${s}`)]))]));
  const same = after.goals.filter(([t, g]) => JSON.stringify(byTime.get(t.toFixed(6))) === JSON.stringify(g)).length;
  const pressed = after.goals.filter(([, g]) => g.some((f) => f > 0)).length;
  check(same === after.goals.length && pressed > 100,
    `streamed goals are the CSV's on ${same} of ${after.goals.length} frames (${pressed} pressing)`);
  await canvasShot(page, 'view', 'live');
  const drawn = await drawnShare(page, 'live');
  check(drawn > 0.05, `canvas is not blank: ${(drawn * 100).toFixed(1)} % drawn`);
  check(errors.length === 0 && !after.error, `no page errors ${JSON.stringify(errors)} ${after.error}`);
} finally {
  await browser.close();
  live.kill('SIGTERM');
}
const end = await exited;
check(end.code === 0, `frethand live stops on SIGTERM with exit 0 (${end.code}, ${end.signal})`);
console.log(failures ? `${failures} checks failed` : 'all checks passed');
process.exit(failures ? 1 : 0);
