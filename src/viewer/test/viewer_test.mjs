// CTest `viewer`: `frethand view` serves the viewer, headless Debian chromium (through
// playwright-core) plays it for two seconds; the frame counter must advance, the canvas must not
// be blank and must show the goal (blue) and contact (red) spheres of a chord, the skinned hand
// mesh (its pixels change when the bone view turns it translucent), a different picture at
// another time, and both cameras (player, audience; key C) must draw it; the server must refuse
// paths outside its folders; the compared take, written with both hands, must hold both skinned
// hands and the plectrum, their joints where the GLB's own nodes and keys put them;
// `frethand render --at 1.0,2.5` must write two PNGs of at least 640x360, `--camera audience` a
// different one, and `--camera guitar --hands both` another than `--hands left`; the two-hand
// take alone from the guitar view must change when its picking hand is hidden. Exit 77
// (skipped) when chromium or node_modules are missing.
//   node viewer_test.mjs --frethand BIN --tab FILE --workdir DIR
import { spawn, execFile } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, rmSync } from 'node:fs';
import { connect } from 'node:net';
import { join } from 'node:path';
import { promisify } from 'node:util';
import { testArgs, requireBrowser } from './harness.mjs';

const args = testArgs();
requireBrowser();
const { launch, viewerReady, settle, canvasShot, drawnShare } = await import('../browser.mjs');
const shoot = (page, name) => canvasShot(page, 'view', name);

let failures = 0, checks = 0;
function check(ok, what) {
  ++checks;
  if (!ok) ++failures;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
}

// Share of pixels whose colour differs (sum of |dr| + |dg| + |db| > 48) between two shots,
// leaving out pixels of the bone view's own yellow in the second.
function differing(page, a, b) {
  return page.evaluate(([a, b]) => {
    const p = window.shots[a], q = window.shots[b];
    let n = 0;
    for (let i = 0; i < p.length; i += 4) {
      const bone = q[i] > 200 && q[i + 1] > 150 && q[i + 2] < 120 && q[i] - q[i + 2] > 120;
      if (!bone && Math.abs(p[i] - q[i]) + Math.abs(p[i + 1] - q[i + 1]) + Math.abs(p[i + 2] - q[i + 2]) > 48) ++n;
    }
    return n / (p.length / 4);
  }, [a, b]);
}
rmSync(args.workdir, { recursive: true, force: true });
mkdirSync(args.workdir, { recursive: true });

// Raw HTTP, so that "..", broken escapes and odd methods reach the server unnormalised.
function rawRequest(port, text) {
  return new Promise((resolve, reject) => {
    const socket = connect(port, '127.0.0.1', () => socket.end(text));
    let data = '';
    socket.on('data', (d) => (data += d));
    socket.on('end', () => resolve(data.split('\r\n')[0]));
    socket.on('error', reject);
  });
}

// A take for the side-by-side half, written by `frethand play` with both hands and a pick.
const otherGlb = join(args.workdir, 'other.glb');
await promisify(execFile)(args.frethand, ['play', args.tab, '--performer', 'procedural', '--fps', '30',
  '--hands', 'both', '--picking', 'pick', '-o', otherGlb]);

// A node's position in the neck's frame at frame k, read from the GLB alone: the nodes' static
// translation and rotation, replaced by the animation's key k (keys lie at the frame times),
// composed from the node up to the neck (the root, identity).
function glbPositionAt(file, name, k) {
  const glb = readFileSync(file);
  const jsonLength = glb.readUInt32LE(12);
  const gltf = JSON.parse(glb.subarray(20, 20 + jsonLength).toString());
  const bin = 20 + jsonLength + 8;
  const floats = (accessor) => {
    const view = gltf.bufferViews[gltf.accessors[accessor].bufferView];
    const start = glb.byteOffset + bin + view.byteOffset;
    return new Float32Array(glb.buffer.slice(start, start + view.byteLength));
  };
  const nodes = gltf.nodes.map((n) => ({ translation: n.translation ?? [0, 0, 0], rotation: n.rotation ?? [0, 0, 0, 1] }));
  const animation = gltf.animations[0];
  for (const c of animation.channels) {
    if (c.target.path === 'scale') continue;
    const n = c.target.path === 'rotation' ? 4 : 3;
    nodes[c.target.node][c.target.path] = Array.from(floats(animation.samplers[c.sampler].output).slice(n * k, n * k + n));
  }
  const parent = [];
  gltf.nodes.forEach((n, i) => (n.children ?? []).forEach((c) => (parent[c] = i)));
  // v' = q v q* for a unit quaternion (x, y, z, w).
  const rotate = ([x, y, z, w], v) => {
    const t = [2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])];
    return [v[0] + w * t[0] + y * t[2] - z * t[1], v[1] + w * t[1] + z * t[0] - x * t[2], v[2] + w * t[2] + x * t[1] - y * t[0]];
  };
  let node = gltf.nodes.findIndex((n) => n.name === name);
  if (node < 0) throw new Error(`${file}: no node ${name}`);
  let p = [0, 0, 0];
  for (; gltf.nodes[node].name !== 'neck'; node = parent[node]) {
    const r = rotate(nodes[node].rotation, p);
    p = r.map((v, i) => v + nodes[node].translation[i]);
  }
  return p;
}

const server = spawn(args.frethand, ['view', args.tab, '--performer', 'procedural', '--port', '0', '--compare', otherGlb],
  { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((resolve, reject) => {
  let out = '';
  server.stdout.on('data', (d) => {
    out += d;
    const m = /http:\/\/127\.0\.0\.1:\d+\/\S*/.exec(out);
    if (m) resolve(m[0]);
  });
  server.on('exit', (code) => reject(new Error(`frethand view exited (${code}) before printing a URL`)));
});
const port = Number(new URL(url).port);
console.log(`frethand view: ${url}`);

const browser = await launch();
try {
  for (const [request, status] of [
    ['GET /../../../../etc/passwd HTTP/1.1\r\n\r\n', 404],
    ['GET /data/../../../../etc/passwd HTTP/1.1\r\n\r\n', 404],
    ['GET /%2e%2e/%2e%2e/etc/passwd HTTP/1.1\r\n\r\n', 404],
    ['GET /data/a%00.glb HTTP/1.1\r\n\r\n', 400],
    ['DELETE /data/a.glb HTTP/1.1\r\n\r\n', 405],
    ['garbage\r\n\r\n', 400],
    ['GET /data/tab.json HTTP/1.1\r\n\r\n', 200],
  ])
    check((await rawRequest(port, request)).startsWith(`HTTP/1.1 ${status}`),
      `server answers ${status} to ${JSON.stringify(request.split('\r\n')[0])}`);

  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(url);
  await viewerReady(page);
  const s0 = await page.evaluate(() => window.frethandViewer.state());
  check(s0.takes === 2, `two takes side by side (${s0.takes})`);
  const counter = () => page.$eval('#frame-counter', (e) => Number(e.dataset.frame));
  const f0 = await counter();
  await page.waitForTimeout(2000);
  const f1 = await counter();
  // Two seconds at 60 fps is 120 frames; a slow software renderer still draws several times.
  check(f1 - f0 >= 30, `frame counter advanced while playing: ${f0} -> ${f1}`);
  check(errors.length === 0, `no page errors ${JSON.stringify(errors)}`);

  // At 1.0 s the tab (Fingering.gpx) holds a C chord: fretted notes, so goal spheres and the
  // contacts of the fingers that reach them. Pixel census of the WebGL canvas.
  await page.evaluate(() => window.frethandViewer.pause());
  await page.evaluate(() => window.frethandViewer.seek(1.0));
  await settle(page);
  await shoot(page, 'chord');
  const census = await page.evaluate(() => {
    const d = window.shots.chord;
    let drawn = 0, blue = 0, red = 0;
    const bg = [0x1b, 0x1e, 0x24];
    for (let i = 0; i < d.length; i += 4) {
      const [r, gr, b] = [d[i], d[i + 1], d[i + 2]];
      if (Math.abs(r - bg[0]) + Math.abs(gr - bg[1]) + Math.abs(b - bg[2]) > 24) ++drawn;
      if (b > 150 && b > r + 60 && b > gr + 30) ++blue;
      if (r > 150 && r > gr + 80 && r > b + 80) ++red;
    }
    return { drawn, blue, red, total: d.length / 4 };
  });
  check(census.drawn > 0.05 * census.total, `canvas is not blank: ${census.drawn} of ${census.total} pixels drawn`);
  check(census.blue > 20, `goal spheres (blue) visible: ${census.blue} pixels`);
  check(census.red > 20, `contact spheres (red) visible: ${census.red} pixels`);
  const shot = join(args.workdir, 'viewer.png');
  await page.screenshot({ path: shot });
  console.log(`screenshot: ${shot}`);

  // The hand is the skinned mesh: the bone view (key B) turns it translucent over the bones, so
  // every pixel it covers changes. Then another time of the take, and the other camera (key C).
  const view = (s) => page.evaluate(() => window.frethandViewer.state()).then((st) => st[s]);
  await shoot(page, 'player-1.0');
  await page.keyboard.press('KeyB');
  await settle(page);
  check(await view('bones'), 'key B turns the bone view on');
  await shoot(page, 'bones-1.0');
  const skin = await differing(page, 'player-1.0', 'bones-1.0');
  check(skin > 0.01, `the skinned hand covers the canvas: ${(100 * skin).toFixed(1)} % of its pixels change in the bone view`);
  await page.keyboard.press('KeyB');
  await page.evaluate(() => window.frethandViewer.seek(6.25));
  await settle(page);
  await shoot(page, 'player-6.25');
  const moved = await differing(page, 'player-1.0', 'player-6.25');
  check(moved > 0.01, `another time draws another picture: ${(100 * moved).toFixed(1)} % of the pixels differ (1.0 s, 6.25 s)`);
  await page.evaluate(() => window.frethandViewer.seek(1.0));
  await page.keyboard.press('KeyC');
  await settle(page);
  check(await view('camera') === 'audience', 'key C switches to the audience camera');
  await shoot(page, 'audience-1.0');
  const drawn = await drawnShare(page, 'audience-1.0');
  const other = await differing(page, 'player-1.0', 'audience-1.0');
  check(drawn > 0.05 && other > 0.05, `the audience camera draws ${(100 * drawn).toFixed(1)} % of the canvas, ${(100 * other).toFixed(1)} % unlike the player's`);
  await page.evaluate(() => window.frethandViewer.bones(true));
  await settle(page);
  await shoot(page, 'audience-bones');
  const skinFront = await differing(page, 'audience-1.0', 'audience-bones');
  check(skinFront > 0.01, `the audience camera shows the skinned hand: ${(100 * skinFront).toFixed(1)} % of its pixels change in the bone view`);
  await page.screenshot({ path: join(args.workdir, 'viewer-audience-bones.png') });
  await page.evaluate(() => { window.frethandViewer.bones(false); window.frethandViewer.camera('player'); });

  // The compared take has both hands: two skinned meshes of 21 bones each and the plectrum,
  // every one where the GLB puts it at a frame (take b is written at 30 fps).
  const hands = await page.evaluate(() => window.frethandViewer.hands(1));
  check(hands.skins === 2 && hands.bones.join() === '21,21' && hands.plectrum,
    `the two-hand take shows both skinned hands and the plectrum (${JSON.stringify(hands)})`);
  // The forearm is drawn from the elbow to the wrist, as long as picking_hand.hpp's forearm.
  check(Math.abs(hands.forearm - 0.26) < 1e-6, `the two-hand take draws the 0.26 m forearm (${hands.forearm} m)`);
  const k = 45;
  await page.evaluate((t) => window.frethandViewer.seek(t), k / 30);
  await settle(page);
  let worst = 0;
  for (const name of ['wrist', 'index_tip', 'forearm_r', 'wrist_r', 'thumb_tip_r', 'index_tip_r', 'ring_tip_r', 'plectrum']) {
    const shown = await page.evaluate((n) => window.frethandViewer.joint(n, 1), name);
    const stored = glbPositionAt(otherGlb, name, k);
    worst = Math.max(worst, Math.hypot(...shown.map((v, i) => v - stored[i])));
  }
  check(worst < 1e-5, `both hands' joints and the plectrum lie where the GLB puts them at frame ${k}: worst ${(worst * 1e3).toFixed(5)} mm`);
  // The picking hand is on the screen: the two-hand take alone from the guitar view, whose
  // picture changes when its skin and the plectrum are hidden.
  const pair = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  await pair.goto(`${url.split('?')[0]}?a=data/b.glb&paused=1&t=1.5&camera=guitar`);
  await viewerReady(pair);
  await settle(pair);
  await canvasShot(pair, 'view', 'both-hands');
  await pair.evaluate(() => window.frethandViewer.showPickingHand(0, false));
  await settle(pair);
  await canvasShot(pair, 'view', 'fretting-hand');
  const picking = await differing(pair, 'both-hands', 'fretting-hand');
  check(picking > 0.002, `the picking hand is drawn: ${(100 * picking).toFixed(2)} % of the pixels change without it`);

  // Without its tab file the strip is rebuilt from the goal markers: every fretted note of the
  // tab (`frethand notes --json`, served beside the take) must lie inside a marker note of the
  // same string and fret (repeated notes merge while the goal stays shown).
  const bare = await browser.newPage();
  await bare.goto(`${url.split('?')[0]}?a=data/a.glb&paused=1`);
  await viewerReady(bare);
  const fromMarkers = await bare.evaluate(() => window.frethandViewer.tab());
  const tab = await (await fetch(`${url.split('?')[0]}data/tab.json`)).json();
  const frame = 1 / 60 + 1e-6;
  const uncovered = tab.notes.filter((n) => n.fret > 0 && !fromMarkers.notes.some((m) =>
    m.string === n.string && m.fret === n.fret && m.onset <= n.onset + frame &&
    n.onset + n.duration <= m.onset + m.duration + frame));
  check(fromMarkers.from_markers && fromMarkers.notes.length > 0 && uncovered.length === 0,
    `tab from goal markers covers every fretted note (${fromMarkers.notes.length} marker notes, ` +
    `uncovered ${JSON.stringify(uncovered.slice(0, 3))})`);
} finally {
  await browser.close();
  server.kill('SIGTERM');
}
const code = await new Promise((resolve) => server.on('exit', (c) => resolve(c)));
check(code === 0, `frethand view stops cleanly on SIGTERM (exit ${code})`);

// frethand render: one PNG per time, >= 640x360 (read from the PNG's IHDR chunk).
const out = join(args.workdir, 'render');
await promisify(execFile)(args.frethand, ['render', args.tab, '--performer', 'procedural', '--at', '1.0,2.5', '-o', out]);
const stem = args.tab.split('/').pop().replace(/\.[^.]*$/, '');
const readPng = (file) => {
  const png = existsSync(file) ? readFileSync(file) : Buffer.alloc(0);
  const isPng = png.length > 24 && png.toString('latin1', 1, 4) === 'PNG';
  return { png, isPng, w: isPng ? png.readUInt32BE(16) : 0, h: isPng ? png.readUInt32BE(20) : 0 };
};
for (const t of ['1.00', '2.50']) {
  const file = join(out, `${stem}-${t}s.png`);
  const { isPng, w, h } = readPng(file);
  check(isPng && w >= 640 && h >= 360, `render wrote ${file} (${w}x${h})`);
}
// --camera audience: the same time from the front is another picture; a view it does not know
// is a usage error.
const front = join(args.workdir, 'render-audience');
await promisify(execFile)(args.frethand, ['render', args.tab, '--performer', 'procedural', '--at', '1.0', '--camera', 'audience', '-o', front]);
const player = readPng(join(out, `${stem}-1.00s.png`)), audience = readPng(join(front, `${stem}-1.00s.png`));
check(audience.isPng && audience.w >= 640 && !audience.png.equals(player.png),
  `render --camera audience wrote another picture (${audience.w}x${audience.h})`);
const bad = await promisify(execFile)(args.frethand, ['render', args.tab, '--at', '1.0', '--camera', 'sideways', '-o', front])
  .then(() => ({ code: 0, stderr: '' }), (e) => ({ code: e.code, stderr: e.stderr }));
check(bad.code === 1 && /--camera takes player, audience or guitar/.test(bad.stderr),
  `render --camera sideways is refused (exit ${bad.code}: ${bad.stderr.trim()})`);
// --camera guitar --hands both: the picking hand is drawn too, so the picture differs from the
// fretting hand's alone from the same view.
const shots = {};
for (const hands of ['left', 'both']) {
  const dir = join(args.workdir, `render-guitar-${hands}`);
  await promisify(execFile)(args.frethand, ['render', args.tab, '--performer', 'procedural', '--at', '1.0', '--camera', 'guitar', '--hands', hands, '-o', dir]);
  shots[hands] = readPng(join(dir, `${stem}-1.00s.png`));
}
check(shots.both.isPng && shots.left.isPng && !shots.both.png.equals(shots.left.png),
  `render --camera guitar --hands both wrote another picture than the fretting hand's alone (${shots.both.w}x${shots.both.h})`);

console.log(`${checks - failures} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
