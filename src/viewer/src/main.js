// frethand viewer: plays one or two glTF takes of `frethand play` over one clock, with the tab
// scrolling underneath. Query: ?a=URL[&la=LABEL][&b=URL&lb=LABEL][&tab=URL][&title=T][&t=SECONDS]
// [&paused=1][&speed=X][&camera=player|audience|guitar][&cam=X,Y,Z[,UX,UY,UZ]][&bones=1]; &live=URL
// (`frethand live --view`): take a's bones follow the frames of that Server-Sent Events stream.
// window.frethandViewer is the page's API for `frethand render` and tests.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { loadTake } from './take.js';
import { TabStrip } from './tabstrip.js';
import { CAMERAS, world } from './stage.js';

const $ = (id) => document.getElementById(id);
const ui = {
  canvas: $('view'), stage: $('stage'), play: $('play'), scrub: $('scrub'), time: $('time'),
  counter: $('frame-counter'), speed: $('speed'), loop: $('loop'), follow: $('follow'),
  split: $('split'), open: $('open'), title: $('title'), message: $('message'),
  camera: $('camera'), bones: $('bones'),
  labels: [$('label-a'), $('label-b')],
};

const renderer = new THREE.WebGLRenderer({ canvas: ui.canvas, antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setClearColor(0x1b1e24);
const camera = new THREE.PerspectiveCamera(35, 1, 0.005, 10);
let controls = new OrbitControls(camera, ui.canvas);
const tabStrip = new TabStrip($('tab'));

const state = { takes: [], worlds: [], time: 0, playing: false, renders: 0, bones: false };

const view = { name: 'player', offset: new THREE.Vector3(), aim: new THREE.Vector3(), up: new THREE.Vector3(), allHands: false };
const followed = new THREE.Vector3();

function frameCamera() {
  const centre = state.takes[0].handCentre(undefined, view.allHands).add(view.aim);
  camera.up.copy(view.up);
  // OrbitControls fixes its orbit's up when it is made, so a new view gets new controls.
  controls.dispose();
  controls = new OrbitControls(camera, ui.canvas);
  controls.target.copy(centre);
  camera.position.copy(centre).add(view.offset);
  followed.copy(centre);
  controls.update();
}

function setCamera(name, custom) {
  if (!CAMERAS[name]) throw new Error(`camera ${name}: not ${Object.keys(CAMERAS).join(', ')}`);
  view.name = name;
  view.allHands = Boolean(CAMERAS[name].allHands);
  view.offset.copy(CAMERAS[name].offset);
  view.aim.copy(CAMERAS[name].aim);
  view.up.copy(CAMERAS[name].up);
  if (custom?.length >= 3) view.offset.fromArray(custom);
  if (custom?.length >= 6) view.up.fromArray(custom, 3).normalize();
  ui.camera.value = name;
  if (state.takes.length) frameCamera(), render();
}

function setBones(on) {
  state.bones = Boolean(on);
  ui.bones.checked = state.bones;
  for (const t of state.takes) t.showBones(state.bones);
  if (state.takes.length) render();
}

// Follow the hand along the neck (z) only; `snap` jumps there (seek), else it eases.
function follow(dt, snap) {
  if (!ui.follow.checked || !state.takes.length) return;
  const centre = state.takes[0].handCentre(undefined, view.allHands);
  const k = snap ? 1 : 1 - Math.exp(-dt * 4);
  const dz = (centre.z - followed.z) * k;
  followed.z += dz;
  controls.target.z += dz;
  camera.position.z += dz;
}

function resize() {
  const w = ui.stage.clientWidth, h = ui.stage.clientHeight;
  if (ui.canvas.width !== Math.round(w * renderer.getPixelRatio()) ||
      ui.canvas.height !== Math.round(h * renderer.getPixelRatio()))
    renderer.setSize(w, h, false);
  return [w, h];
}

function render() {
  const [w, h] = resize();
  const split = ui.split.checked && state.worlds.length > 1;
  const shown = split ? state.worlds : state.worlds.slice(0, 1);
  const vw = w / shown.length;
  camera.aspect = vw / h;
  camera.updateProjectionMatrix();
  renderer.setScissorTest(shown.length > 1);
  shown.forEach((wld, i) => {
    renderer.setViewport(i * vw, 0, vw, h);
    renderer.setScissor(i * vw, 0, vw, h);
    renderer.render(wld, camera);
  });
  ui.labels[1].hidden = !split;
  state.renders++;
}

function duration() {
  return Math.max(0, ...state.takes.map((t) => t.duration));
}
function fps() {
  return state.takes[0]?.fps || 60;
}
function frameAt(t) {
  return state.takes.length ? state.takes[0].frameAt(t) : 0;
}

function showTime(snap, dt = 0) {
  for (const t of state.takes) t.setTime(state.time);
  follow(dt, snap);
  const frame = frameAt(state.time);
  const frames = state.takes[0]?.frames || 0;
  ui.counter.textContent = `frame ${frame} / ${Math.max(0, frames - 1)}`;
  ui.counter.dataset.frame = String(frame);
  ui.time.textContent = `${state.time.toFixed(2)} s`;
  if (document.activeElement !== ui.scrub) ui.scrub.value = String(frame);
  tabStrip.draw(state.time);
}

function setPlaying(on) {
  state.playing = on && state.takes.length > 0;
  ui.play.textContent = state.playing ? '❚❚' : '▶';
}

function seek(seconds) {
  state.time = Math.min(Math.max(Number(seconds) || 0, 0), duration());
  showTime(true);
  render();
}

let last = performance.now();
function tick(now) {
  // Wall-clock time, so a slow (software) renderer skips frames instead of slowing down.
  const dt = Math.min(0.25, (now - last) / 1000);
  last = now;
  if (state.playing) {
    state.time += dt * Number(ui.speed.value);
    if (state.time > duration()) {
      if (ui.loop.checked) state.time = 0;
      else (state.time = duration()), setPlaying(false);
    }
  }
  if (state.takes.length) {
    showTime(false, dt);
    controls.update();
    render();
  }
  requestAnimationFrame(tick);
}

function fail(error) {
  ui.message.hidden = false;
  ui.message.textContent = String(error?.message || error);
  api.error = ui.message.textContent;
}

// takes: [{source, label}]; tab: a `frethand notes --json` object or null (then from markers).
async function open(takes, tab, title) {
  const loaded = await Promise.all(takes.map((t) => loadTake(t.source, t.label)));
  state.takes = loaded;
  state.worlds = loaded.map(world);
  ui.split.disabled = loaded.length < 2;
  ui.split.checked = loaded.length > 1;
  loaded.forEach((t, i) => (ui.labels[i].textContent = t.label));
  ui.labels[1].textContent = loaded[1]?.label || '';
  ui.title.textContent = title || '';
  ui.scrub.max = String(Math.max(0, loaded[0].frames - 1));
  tabStrip.setTab(tab || loaded[0].tabFromMarkers(), loaded[0].strings);
  for (const t of loaded) t.showBones(state.bones);
  ui.message.hidden = true;
  state.time = 0;
  showTime(true);
  frameCamera();
  render();
}

async function fetchJson(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return r.json();
}

// Files picked or dropped: up to two .glb/.gltf takes, their .bin files, optionally a tab .json.
async function openFiles(fileList) {
  const files = [...fileList];
  const byName = new Map(files.map((f) => [f.name, f]));
  const takes = files.filter((f) => /\.(glb|gltf)$/i.test(f.name)).slice(0, 2);
  if (!takes.length) throw new Error('pick a .glb or .gltf file written by frethand play');
  const tabFile = files.find((f) => /\.json$/i.test(f.name));
  const tab = tabFile ? JSON.parse(await tabFile.text()) : null;
  const sources = await Promise.all(
    takes.map(async (f) => ({ source: { buffer: await f.arrayBuffer(), files: byName }, label: f.name })));
  setPlaying(false);
  await open(sources, tab, takes.map((f) => f.name).join(' | '));
}

ui.play.addEventListener('click', () => setPlaying(!state.playing));
ui.scrub.addEventListener('input', () => {
  setPlaying(false);
  seek(Number(ui.scrub.value) / fps());
});
ui.split.addEventListener('change', render);
ui.camera.addEventListener('change', () => setCamera(ui.camera.value));
ui.bones.addEventListener('change', () => setBones(ui.bones.checked));
ui.open.addEventListener('change', () => openFiles(ui.open.files).catch(fail));
ui.stage.addEventListener('dragover', (e) => e.preventDefault());
ui.stage.addEventListener('drop', (e) => {
  e.preventDefault();
  openFiles(e.dataTransfer.files).catch(fail);
});
window.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement && e.target.type !== 'checkbox') return;
  if (e.code === 'Space') setPlaying(!state.playing), e.preventDefault();
  if (e.code === 'KeyC') {
    const names = Object.keys(CAMERAS);
    setCamera(names[(names.indexOf(view.name) + 1) % names.length]);
  }
  if (e.code === 'KeyB') setBones(!state.bones);
  if (e.code === 'ArrowRight' || e.code === 'ArrowLeft') {
    setPlaying(false);
    seek((frameAt(state.time) + (e.code === 'ArrowRight' ? 1 : -1)) / fps() + 1e-9);
  }
});

const api = {
  error: null,
  seek,
  play: () => setPlaying(true),
  pause: () => setPlaying(false),
  camera: (name) => setCamera(name),
  bones: (on) => setBones(on),
  // Resolves once every take is loaded and one frame is drawn.
  ready: null,
  tab: () => tabStrip.tab,
  // Live mode: frames received, the latest one, and a joint's position in the neck's frame.
  live: () => ({ frames: live.frames, time: live.last?.time ?? null, goals: live.goals, error: live.error }),
  joint: (name, take = 0) => state.takes[take].jointInNeck(name),
  // A take's hands: skinned meshes, bones per hand, whether it holds a plectrum, the forearm's
  // drawn length (0: none).
  hands: (take = 0) => {
    const t = state.takes[take];
    return {
      skins: t.skins.length, bones: t.hands.map((h) => h.length), plectrum: Boolean(t.plectrum),
      forearm: t.forearmLimb ? t.forearmLimb.position.length() * 2 : 0,
    };
  },
  showPickingHand: (take, on) => {
    state.takes[take].showPickingHand(on);
    render();
  },
  state: () => ({
    time: state.time, frame: frameAt(state.time), playing: state.playing, renders: state.renders,
    frames: state.takes[0]?.frames || 0, fps: fps(), duration: duration(), takes: state.takes.length,
    camera: view.name, bones: state.bones,
  }),
};
window.frethandViewer = api;

// The latest frame, and the goals of the latest frames received (time, goal fret per string).
const live = { frames: 0, last: null, goals: [], error: null };

// Take a follows the stream: the joints' names first, then a frame per message, drawn at once.
function followStream(url) {
  const take = state.takes[0];
  const source = new EventSource(url);
  source.addEventListener('joints', (e) => take.goLive(JSON.parse(e.data)));
  source.onmessage = (e) => {
    if (!take.live) return;
    const frame = JSON.parse(e.data);
    take.applyFrame(frame);
    live.frames++;
    live.last = frame;
    live.goals.push([frame.time, frame.goals]);
    if (live.goals.length > 4096) live.goals.shift();
    ui.counter.textContent = `live frame ${live.frames}`;
    ui.time.textContent = `${frame.time.toFixed(2)} s`;
    follow(1 / fps(), false);
    render();
  };
  source.onerror = () => (live.error = 'the stream closed');
}

async function start() {
  const q = new URLSearchParams(location.search);
  const takes = [];
  for (const key of ['a', 'b'])
    if (q.get(key)) takes.push({ source: q.get(key), label: q.get(`l${key}`) || q.get(key) });
  if (!takes.length) {
    fail('no animation: open a .glb/.gltf written by `frethand play`, or start `frethand view FILE`');
    return;
  }
  const tab = q.get('tab') ? await fetchJson(q.get('tab')) : null;
  setCamera(q.get('camera') || 'player', q.get('cam')?.split(',').map(Number));
  state.bones = q.get('bones') === '1';
  await open(takes, tab, q.get('title'));
  if (q.get('speed')) ui.speed.value = q.get('speed');
  if (q.get('t')) seek(q.get('t'));
  setPlaying(q.get('paused') !== '1');
  if (q.get('live')) followStream(q.get('live'));
}

api.ready = start().catch((e) => {
  fail(e);
  throw e;
});
requestAnimationFrame(tick);
