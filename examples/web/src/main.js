// The frethand web example: alphaTab renders and plays a tab, and the frethand WebAssembly
// synthesizer, given the same file, moves the viewer's three.js hand along with the player's
// cursor every animation frame (seeks and tempo changes included).
// Query: ?tab=URL[&performer=neural|procedural][&model=URL][&camera=player|audience].
// window.frethandWeb (ready, seek, state, frameTime, setSpeed) is what the test drives.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import * as alphaTab from '@coderline/alphatab';
import { loadFrethand } from 'frethand';
import { loadTake } from '../../../src/viewer/src/take.js';
import { CAMERAS, world } from '../../../src/viewer/src/stage.js';

const $ = (id) => document.getElementById(id);
const query = new URLSearchParams(location.search);
const tabUrl = query.get('tab');
const performer = query.get('performer') || 'neural';

const renderer = new THREE.WebGLRenderer({ canvas: $('hand'), antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setClearColor(0x1b1e24);
const camera = new THREE.PerspectiveCamera(35, 1, 0.005, 10);
const controls = new OrbitControls(camera, $('hand'));

// The hand follows `time` (seconds of the score, from the player); the synthesizer has played
// frames 0..shown, and steps on (or starts again, for a seek back) to the frame of `time`.
const state = { time: 0, shown: -1, frame: null, renders: 0, playing: false, speed: 1, seeks: 0 };
const player = { position: 0, stamp: 0, seeks: 0 };

function fail(error) {
  $('message').hidden = false;
  $('message').textContent = String(error?.message || error);
}

async function fetchBytes(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return new Uint8Array(await r.arrayBuffer());
}

function frameAt(seconds, fps) {
  return Math.max(0, Math.floor(seconds * fps + 1e-6));
}

let frethand, tab, synth, take, joints, scene, modelBytes;

// The take's scene from one frame through the library's glTF exporter (guitar, skinned hand),
// shown by the viewer's Take; its animation is left alone: the bones are set every frame.
async function buildScene() {
  synth.start();
  const first = synth.step().pose.slice();
  const glb = tab.toGlb(first, synth.fps);
  take = await loadTake({ buffer: glb.buffer }, 'frethand');
  take.mixer.stopAllAction();
  for (const kind of ['goal', 'contact']) for (const m of take.markers[kind]) if (m) m.visible = false;
  const byName = new Map(take.bones.map((b) => [b.name, b]));
  joints = frethand.jointNames().map((name) => byName.get(name));
  if (joints.some((j) => !j)) throw new Error('the glTF lacks a joint of the frethand skeleton');
  scene = world(take);
  synth.start();
  state.shown = -1;
}

function showFrame(frame) {
  const r = frame.rotations;
  for (let j = 0; j < joints.length; ++j) joints[j].quaternion.set(r[4 * j], r[4 * j + 1], r[4 * j + 2], r[4 * j + 3]);
  // The wrist's translation: the pose's wrist position in the engine frame, M = diag(1, 1, -1).
  joints[0].position.set(frame.pose[0], frame.pose[1], -frame.pose[2]);
}

// Steps the synthesizer to the frame of `seconds` (a seek back starts it again: each frame
// depends on the ones before it).
function follow(seconds) {
  const k = frameAt(seconds, synth.fps);
  if (k < state.shown) {
    synth.start();
    state.shown = -1;
  }
  while (state.shown < k) {
    state.frame = synth.step();
    ++state.shown;
  }
  if (state.frame) showFrame(state.frame);
}

// The viewer's camera views (stage.js), aimed at the hand and following it along the neck (z).
const followed = new THREE.Vector3();
function aimCamera() {
  const view = CAMERAS[query.get('camera') || 'player'];
  const centre = take.handCentre().add(view.aim);
  camera.up.copy(view.up);
  controls.target.copy(centre);
  camera.position.copy(centre).add(view.offset);
  followed.copy(centre);
  controls.update();
}
function followHand() {
  const dz = (take.handCentre().z - followed.z) * 0.1;
  followed.z += dz;
  controls.target.z += dz;
  camera.position.z += dz;
  controls.update();
}

function render() {
  const canvas = $('hand');
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * renderer.getPixelRatio())) renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  renderer.render(scene, camera);
  state.renders++;
}

// The player reports its position every few tens of milliseconds; between reports the time
// runs on at the playback speed, for a quarter second at most (a stalled player stops the hand).
function tick(now) {
  if (synth && scene) {
    state.seeks = player.seeks;
    const since = state.playing && player.stamp ? Math.min(0.25, (now - player.stamp) / 1000) : 0;
    const t = Math.max(0, player.position + since * state.speed);
    // While playing, a report a little behind the run-on time holds the hand instead of
    // starting the synthesizer again from frame 0.
    if (!(state.playing && t < state.time && state.time - t < 0.3)) state.time = t;
    follow(state.time);
    followHand();
    $('time').textContent = `${state.time.toFixed(2)} s, frame ${state.shown}`;
    render();
  }
  requestAnimationFrame(tick);
}

function startAlphaTab(bytes) {
  const api = new alphaTab.AlphaTabApi($('score'), {
    core: { fontDirectory: 'alphatab/font/', useWorkers: true },
    display: { layoutMode: alphaTab.LayoutMode.Horizontal, scale: 0.9 },
    player: {
      playerMode: alphaTab.PlayerMode.EnabledSynthesizer,
      soundFont: 'alphatab/soundfont/sonivox.sf2',
      scrollElement: $('score-wrap'),
    },
  });
  api.playerPositionChanged.on((e) => {
    player.position = e.currentTime / 1000;
    player.stamp = performance.now();
    if (e.isSeek) ++player.seeks;
  });
  api.playerStateChanged.on((e) => {
    state.playing = e.state === alphaTab.synth.PlayerState.Playing;
    $('play').textContent = state.playing ? '❚❚' : '▶';
  });
  const ready = new Promise((resolve) => api.playerReady.on(resolve));
  const rendered = new Promise((resolve) => api.renderFinished.on(resolve));
  api.error.on((e) => fail(e));
  api.load(bytes);
  $('play').addEventListener('click', () => api.playPause());
  $('speed').addEventListener('change', () => setSpeed(Number($('speed').value)));
  function setSpeed(x) {
    api.playbackSpeed = x;
    state.speed = x;
  }
  return { api, ready, rendered, setSpeed };
}

async function start() {
  if (!tabUrl) throw new Error('no tab: open this page with ?tab=URL of a Guitar Pro, MusicXML or alphaTex file');
  const name = decodeURIComponent(tabUrl.split('/').pop());
  $('title').textContent = `${name} (${performer})`;
  const [bytes, library] = await Promise.all([fetchBytes(tabUrl), loadFrethand({ wasmUrl: 'frethand_wasm.wasm' })]);
  frethand = library;
  tab = frethand.readTab(bytes, name);
  if (performer === 'procedural') {
    synth = frethand.createProceduralSynth();
  } else {
    modelBytes = await fetchBytes(query.get('model') || 'models/baseline.fhm');
    const model = frethand.loadModel(modelBytes);
    synth = frethand.createSynth(model);
    model.free(); // the synthesizer keeps the weights
  }
  synth.schedule(tab);
  await buildScene();
  follow(0);
  aimCamera();
  render();
  const score = startAlphaTab(bytes);
  await Promise.all([score.ready, score.rendered]);
  return score;
}

// Wall-clock time of synth.step over the whole take, `passes` times from the start on a
// second synthesizer: the median of the passes' mean per frame, in microseconds.
function frameTime(passes = 5) {
  const model = modelBytes && frethand.loadModel(modelBytes);
  const timed = model ? frethand.createSynth(model) : frethand.createProceduralSynth();
  model?.free();
  timed.schedule(tab);
  const frames = frethand.frameCount(tab.endTime + 0.5, timed.fps);
  const perFrame = [];
  for (let p = 0; p < passes; ++p) {
    timed.start();
    const t0 = performance.now();
    for (let k = 0; k < frames; ++k) timed.step();
    perFrame.push(((performance.now() - t0) * 1000) / frames);
  }
  timed.free();
  perFrame.sort((a, b) => a - b);
  return { frames, passes, microseconds: perFrame[Math.floor(passes / 2)] };
}

const ready = start().then((score) => (window.frethandWeb.score = score));
ready.catch(fail);

window.frethandWeb = {
  ready,
  // Moves alphaTab's player to `seconds`; resolves once the hand has followed the player there.
  seek(seconds) {
    const seeks = player.seeks;
    window.frethandWeb.score.api.timePosition = seconds * 1000;
    return new Promise((resolve) => {
      const wait = () => (state.seeks > seeks ? resolve(window.frethandWeb.state()) : requestAnimationFrame(wait));
      requestAnimationFrame(wait);
    });
  },
  setSpeed: (x) => window.frethandWeb.score.setSpeed(x),
  frameTime,
  state: () => ({
    time: state.time, frame: state.shown, renders: state.renders, playing: state.playing,
    playerTime: player.position, speed: state.speed, fps: synth?.fps,
    fingertips: state.frame ? Array.from(state.frame.fingertips) : null,
  }),
};
requestAnimationFrame(tick);
