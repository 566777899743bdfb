// CTest `wasm_native`: the WebAssembly module (build-wasm/npm) against the native CLI on the same
// tabs, every frame against `frethand play -o OUT.csv` and the F1 against `frethand eval --json`
// (to its 6 decimals), for the neural performer (shipped Baseline, IK) and the procedural one.
// Every pose value of every frame must be within 1e-5 (rad, m). Both builds compute the same
// bits: IEEE arithmetic without contraction, and the trigonometry of core/portable_math.hpp
// instead of the C library's (glibc and musl differ in last bits, which the Baseline's history
// and the IK's discrete choices once grew to 4e-5 and 0.16 rad); what remains is the module's
// float32 output (about 6e-7). The picking hand (Tab.picking, the wrapper's Picking) against the
// CLI's two-hand CSV: every frame's pose and plectrum tip within 1e-5, every value finite, the
// tip between the fretboard's last fret and the bridge, and the tab's first note plucked at its
// onset: the tip crosses its string's plane (fretboard.hpp's string_x, from `frethand constants`)
// within a frame of it, at or below the string's top.
// Usage: node wasm_vs_native.mjs --frethand CLI --module frethand.mjs --model baseline.fhm
//   --workdir DIR TAB...  (a TAB whose corpus folder is absent is skipped with a message)
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
const option = (name) => {
  const i = args.indexOf(name);
  if (i < 0 || i + 1 >= args.length) throw new Error(`missing ${name}`);
  const value = args[i + 1];
  args.splice(i, 2);
  return value;
};
const cli = option('--frethand'), modulePath = option('--module'), modelPath = option('--model');
const workdir = option('--workdir');
const corpus = option('--corpus');
mkdirSync(workdir, { recursive: true });
if (!existsSync(modulePath)) {
  console.error(`${modulePath}: no WebAssembly build; run scripts/build_wasm.sh`);
  process.exit(1);
}
const { loadFrethand } = await import(pathToFileURL(modulePath));
const frethand = await loadFrethand();
const model = frethand.loadModel(readFileSync(modelPath));

const POSE = 31;
const WRIST = 6; // pose[0..5]: wrist position and rotation
const TOLERANCE = 1e-5;
let failures = 0, passed = 0;

// Poses (frames x 31) from `frethand play` CSV: time, then the 31 pose values.
function nativePoses(tab, performerArgs) {
  const csv = join(workdir, `${basename(tab)}.${performerArgs.length ? 'procedural' : 'neural'}.csv`);
  execFileSync(cli, ['play', tab, ...performerArgs, '-o', csv], { stdio: ['ignore', 'ignore', 'inherit'] });
  const rows = readFileSync(csv, 'utf8').trim().split('\n').slice(1);
  return rows.map((line) => line.split(',').slice(1, 1 + POSE).map(Number));
}

function compare(tab, performer) {
  const performerArgs = performer === 'procedural' ? ['--performer', 'procedural'] : [];
  const native = nativePoses(tab, performerArgs);
  const nativeEval = JSON.parse(execFileSync(cli, ['eval', tab, ...performerArgs, '--json'], { encoding: 'utf8' }));
  const score = frethand.readTab(readFileSync(tab), basename(tab));
  const synth = performer === 'procedural'
    ? frethand.createProceduralSynth({ seed: 1 })
    : frethand.createSynth(model, { ik: true });
  synth.schedule(score);
  synth.start();
  const frames = frethand.frameCount(score.endTime + 0.5, synth.fps);
  const label = `${basename(tab)} ${performer}`;
  if (frames !== native.length) console.error(`${label}: ${frames} frames, the CLI wrote ${native.length}`);
  const poses = new Float32Array(frames * POSE);
  const worst = { wrist: 0, fingers: 0 }, at = { wrist: 0, fingers: 0 };
  for (let k = 0; k < frames; ++k) {
    const frame = synth.step();
    poses.set(frame.pose, k * POSE);
    for (let i = 0; i < POSE && k < native.length; ++i) {
      const d = Math.abs(frame.pose[i] - native[k][i]);
      const part = i < WRIST ? 'wrist' : 'fingers';
      if (!(d <= worst[part])) (worst[part] = d), (at[part] = k);
    }
  }
  const f1 = score.evaluate(poses, synth.fps).f1;
  synth.free();
  score.free();
  const within = Math.max(worst.wrist, worst.fingers) <= TOLERANCE;
  const ok = frames === native.length && within &&
    Number(f1.toFixed(6)) === nativeEval.f1;
  console.log(`${ok ? 'ok' : 'FAIL'}   ${label}: ${frames} frames, largest difference: wrist ` +
    `${worst.wrist.toExponential(2)} (frame ${at.wrist}), fingers ${worst.fingers.toExponential(2)} ` +
    `(frame ${at.fingers}); ` +
    `F1 ${f1.toFixed(6)} (native ${nativeEval.f1})`);
  if (ok) ++passed;
  else ++failures;
}

const board = JSON.parse(execFileSync(cli, ['constants', '--json'], { encoding: 'utf8' })).fretboard;
// fretboard.hpp's string x at z (string 1 at -spread/2), and where the last fret lies.
const spreadAt = (z) => board.nut_string_spread +
  (board.bridge_string_spread - board.nut_string_spread) * (z / board.scale_length);
const stringX = (s, z) => -0.5 * spreadAt(z) + ((s - 1) * spreadAt(z)) / (board.tuning.length - 1);
const lastFret = board.scale_length * (1 - 2 ** (-board.fret_count / 12));

function comparePicking(tab) {
  const label = `${basename(tab)} picking hand`;
  const csvPath = join(workdir, `${basename(tab)}.picking.csv`);
  execFileSync(cli, ['play', tab, '--performer', 'procedural', '--picking', 'pick', '-o', csvPath],
    { stdio: ['ignore', 'ignore', 'inherit'] });
  const [header, ...rows] = readFileSync(csvPath, 'utf8').trim().split('\n').map((l) => l.split(','));
  const poseColumns = header.slice(1, 1 + POSE).map((name) => header.indexOf(`r_${name}`));
  const tipColumns = ['x', 'y', 'z'].map((a) => header.indexOf(`plectrum_tip_${a}`));
  const score = frethand.readTab(readFileSync(tab), basename(tab));
  const picking = score.picking({ mode: 'pick' });
  const first = score.notes.filter((n) => n.string > 0).sort((a, b) => a.onset - b.onset)[0];
  let worst = 0, finite = true, outside = 0, pluck = Infinity;
  let previous = null;
  for (let k = 0; k < picking.frameCount && k < rows.length; ++k) {
    const f = picking.frame(k);
    finite &&= [...f.pose, ...f.rotations, ...f.plectrum].every(Number.isFinite);
    poseColumns.forEach((c, i) => (worst = Math.max(worst, Math.abs(f.pose[i] - Number(rows[k][c])))));
    const tip = [f.plectrum[3], f.plectrum[4], -f.plectrum[5]]; // engine frame -> fretboard frame
    tip.forEach((v, i) => (worst = Math.max(worst, Math.abs(v - Number(rows[k][tipColumns[i]])))));
    if (!(tip[2] >= lastFret && tip[2] <= board.scale_length)) ++outside;
    const side = tip[0] - stringX(first.string, tip[2]);
    if (previous && (previous.side > 0) !== (side > 0) && tip[1] <= board.string_height) {
      const t = (k - 1 + previous.side / (previous.side - side)) / picking.fps;
      if (Math.abs(t - first.onset) < Math.abs(pluck - first.onset)) pluck = t;
    }
    previous = { side };
  }
  const frames = picking.frameCount;
  const ok = picking.mode === 'pick' && tipColumns.every((c) => c > 0) && frames === rows.length &&
    finite && worst <= TOLERANCE && outside === 0 && Math.abs(pluck - first.onset) <= 1 / picking.fps;
  console.log(`${ok ? 'ok' : 'FAIL'}   ${label}: ${frames} frames (CLI ${rows.length}), largest ` +
    `difference ${worst.toExponential(2)}, finite ${finite}, ${outside} frames with the tip outside ` +
    `the picking zone, string ${first.string} at ${first.onset.toFixed(4)} s plucked at ` +
    `${pluck.toFixed(4)} s`);
  picking.free();
  score.free();
  if (ok) ++passed;
  else ++failures;
}

for (const tab of args) {
  if (tab.startsWith(corpus) && !existsSync(corpus)) {
    console.log(`SKIPPED ${tab}: no corpus at ${corpus}`);
    continue;
  }
  for (const performer of ['neural', 'procedural']) compare(tab, performer);
  comparePicking(tab);
}
model.free();
console.log(`${passed} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
