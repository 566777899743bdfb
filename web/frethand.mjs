// frethand for JavaScript: the C ABI (include/frethand/c_api.h) compiled to WebAssembly,
// wrapped in classes that own their handles. Every failing call throws a FrethandError whose
// message is the library's one line (a tab's "NAME:LINE:COL: ..."). Handles live in the
// module's heap: call free() when done (models, synthesizers and tabs are independent: a
// synthesizer keeps its model's weights alive after model.free()).
import createFrethandModule from './frethand_wasm.mjs';

const POSE_SIZE = 31;
const ROTATION_FLOATS = 84;
const FINGERTIP_FLOATS = 12;
const PLECTRUM_FLOATS = 10; // grip x, y, z, tip x, y, z, rotation x, y, z, w
const JOINT_COUNT = 21;
const NOTE_BYTES = 32; // frethand_note: onset, duration (double); string, fret, finger, track (int32)
const EVALUATION_BYTES = 72; // frethand_evaluation: eight doubles, one int32 (+ padding)
const LOAD_AS_WRITTEN = 1;
const NAMINGS = ['frethand', 'unity', 'ue5', 'mixamo'];
const PICKING_MODES = ['pick', 'fingers', 'auto'];

export class FrethandError extends Error {
  constructor(status, message) {
    super(message);
    this.name = 'FrethandError';
    this.status = status; // "FRETHAND_ERROR_BAD_TAB", ...
  }
}

const isNode = typeof process === 'object' && typeof process.versions?.node === 'string';

// Loads the module. options.wasmBinary: the .wasm bytes; otherwise Node reads the file beside
// this one and a browser fetches it from there (options.wasmUrl to fetch it elsewhere).
export async function loadFrethand(options = {}) {
  let wasmBinary = options.wasmBinary;
  const url = options.wasmUrl ?? new URL('./frethand_wasm.wasm', import.meta.url);
  if (!wasmBinary && isNode && String(url).startsWith('file:')) {
    const { readFile } = await import('node:fs/promises');
    wasmBinary = await readFile(new URL(url));
  } else if (!wasmBinary) {
    const response = await fetch(url);
    if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
    wasmBinary = new Uint8Array(await response.arrayBuffer());
  }
  const wasm = await createFrethandModule({ wasmBinary });
  return new Frethand(wasm);
}

// Calls into the module with scratch memory for out-parameters and strings.
class Heap {
  constructor(wasm) {
    this.wasm = wasm;
    this.scratch = wasm._malloc(64); // out-pointers and doubles, 8-byte aligned
  }
  check(status) {
    if (status === 0) return;
    const w = this.wasm;
    throw new FrethandError(w.UTF8ToString(w._frethand_status_name(status)),
      w.UTF8ToString(w._frethand_last_error()));
  }
  // Runs body(pointer) with `bytes` copied into the module's heap, then frees them.
  withBytes(bytes, body) {
    const data = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
    const p = this.wasm._malloc(Math.max(1, data.length));
    try {
      this.wasm.HEAPU8.set(data, p);
      return body(p, data.length);
    } finally {
      this.wasm._free(p);
    }
  }
  withString(text, body) {
    const size = this.wasm.lengthBytesUTF8(text) + 1;
    const p = this.wasm._malloc(size);
    try {
      this.wasm.stringToUTF8(text, p, size);
      return body(p);
    } finally {
      this.wasm._free(p);
    }
  }
  // A call that writes a handle into *out.
  handle(call) {
    this.check(call(this.scratch));
    return this.wasm.HEAPU32[this.scratch >> 2];
  }
  f32(pointer, count) {
    return new Float32Array(this.wasm.HEAPF32.buffer, pointer, count);
  }
}

export class Frethand {
  constructor(wasm) {
    this.wasm = wasm;
    this.heap = new Heap(wasm);
    this.version = wasm.UTF8ToString(wasm._frethand_version());
    this.abiVersion = wasm._frethand_abi_version();
  }

  // A model file (.fhm, docs/model_format.md) from its bytes.
  loadModel(bytes) {
    const h = this.heap;
    return new Model(h, h.withBytes(bytes, (p, n) =>
      h.handle((out) => this.wasm._frethand_model_load_memory(p, n, out))));
  }

  // The neural synthesizer over a model. options: fps (60), handLength (0.193 m), ik (true),
  // noteCapacity (4096).
  createSynth(model, options = {}) {
    if (!(model instanceof Model) || !model.pointer) throw new TypeError('createSynth: not a loaded Model');
    return this.#synth(options, (o, out) => this.wasm._frethand_synth_create(model.pointer, o, out));
  }

  // The procedural performer (planner + IK, no weights); options as createSynth, and seed (1).
  createProceduralSynth(options = {}) {
    const seed = BigInt(options.seed ?? 1);
    return this.#synth(options, (o, out) => this.wasm._frethand_synth_create_procedural(o, seed, out));
  }

  #synth(options, create) {
    const w = this.wasm, h = this.heap;
    const o = w._malloc(24); // frethand_synth_options: fps, hand_length (double), ik, note_capacity
    try {
      w._frethand_synth_options_default(o);
      if (options.fps !== undefined) w.HEAPF64[o >> 3] = options.fps;
      if (options.handLength !== undefined) w.HEAPF64[(o >> 3) + 1] = options.handLength;
      if (options.ik !== undefined) w.HEAP32[(o >> 2) + 4] = options.ik ? 1 : 0;
      if (options.noteCapacity !== undefined) w.HEAPU32[(o >> 2) + 5] = options.noteCapacity;
      const fps = w.HEAPF64[o >> 3], handLength = w.HEAPF64[(o >> 3) + 1];
      return new Synth(h, h.handle((out) => create(o, out)), fps, handLength);
    } finally {
      w._free(o);
    }
  }

  // A tab from its bytes, in any format frethand reads; `name` (the file's name) hints at the
  // format and starts every error message. options: tempo (BPM for tempo-less formats), track
  // (0-based; default every stringed track), asWritten (each bar once, no repeats or jumps).
  readTab(bytes, name, options = {}) {
    const h = this.heap;
    const flags = options.asWritten ? LOAD_AS_WRITTEN : 0;
    const pointer = h.withBytes(bytes, (p, n) => h.withString(name, (s) => h.handle((out) =>
      this.wasm._frethand_tab_read_memory(p, n, s, options.tempo ?? 0, options.track ?? -1, flags, out))));
    return new Tab(h, pointer);
  }

  // The 21 joints' names, hand.hpp order (wrist first), in a naming set: 'frethand', 'unity',
  // 'ue5' or 'mixamo' (the names the glTF export gives its nodes).
  // hand: 'fretting' or 'picking' (the right hand's names: Right*, *_r, RightHand*).
  jointNames(naming = 'frethand', hand = 'fretting') {
    const set = NAMINGS.indexOf(naming);
    if (set < 0) throw new TypeError(`jointNames: ${naming}: not one of ${NAMINGS.join(', ')}`);
    const name = hand === 'picking' ? this.wasm._frethand_picking_joint_name : this.wasm._frethand_joint_name;
    return Array.from({ length: JOINT_COUNT }, (_, j) => this.wasm.UTF8ToString(name(j, set)));
  }

  // How many frames `frethand play` renders for `seconds` at `fps` (frame k at k / fps).
  frameCount(seconds, fps) {
    return this.wasm._frethand_frame_count(seconds, fps);
  }
}

class Handle {
  constructor(heap, pointer) {
    this.heap = heap;
    this.wasm = heap.wasm;
    this.pointer = pointer;
  }
  live(what) {
    if (!this.pointer) throw new FrethandError('FRETHAND_ERROR_STATE', `${what}: used after free()`);
    return this.pointer;
  }
  // The 21 x 3 bone offsets a C ABI function writes for this handle.
  offsetsFrom(write) {
    const w = this.wasm;
    const p = w._malloc(4 * 63);
    try {
      this.heap.check(write(this.live('boneOffsets'), p, 63));
      return this.heap.f32(p, 63).slice();
    } finally {
      w._free(p);
    }
  }
}

export class Model extends Handle {
  free() {
    if (this.pointer) this.wasm._frethand_model_destroy(this.pointer);
    this.pointer = 0;
  }
}

export class Tab extends Handle {
  constructor(heap, pointer) {
    super(heap, pointer);
    const w = this.wasm;
    const count = w._frethand_tab_note_count(pointer);
    const p = w._malloc(Math.max(1, count) * NOTE_BYTES);
    try {
      heap.check(w._frethand_tab_notes(pointer, p, count));
      this.notes = [];
      for (let i = 0; i < count; ++i) {
        const d = (p + i * NOTE_BYTES) >> 3, n = (p + i * NOTE_BYTES + 16) >> 2;
        const finger = w.HEAP32[n + 2];
        this.notes.push({
          onset: w.HEAPF64[d], duration: w.HEAPF64[d + 1], string: w.HEAP32[n], fret: w.HEAP32[n + 1],
          finger: finger < 0 ? null : finger, track: w.HEAP32[n + 3],
        });
      }
    } finally {
      w._free(p);
    }
    const strings = w._frethand_tab_tuning(pointer, 0, 0);
    const t = w._malloc(4 * strings);
    w._frethand_tab_tuning(pointer, t, strings);
    this.tuning = Array.from(w.HEAP32.subarray(t >> 2, (t >> 2) + strings));
    w._free(t);
    this.endTime = w._frethand_tab_end_time(pointer);
  }

  // The note accuracy of a take performed from this tab (what `frethand eval --json` reports):
  // poses, frames x 31 floats (Float32Array), frame k at k / fps.
  evaluate(poses, fps, options = {}) {
    const w = this.wasm;
    const out = w._malloc(EVALUATION_BYTES);
    try {
      this.#withPoses(poses, (p, frames) => this.heap.check(w._frethand_tab_evaluate(
        this.live('evaluate'), p, frames, fps, options.handLength ?? 0.193, out)));
      const d = out >> 3;
      const names = ['precision', 'recall', 'f1', 'microPrecision', 'microRecall', 'microF1',
        'maxPenetration', 'wristJerk'];
      const r = Object.fromEntries(names.map((name, i) => [name, w.HEAPF64[d + i]]));
      r.jointLimitViolations = w.HEAP32[(out >> 2) + 16];
      return r;
    } finally {
      w._free(out);
    }
  }

  // The take as a binary glTF (what `frethand play -o TAKE.glb` writes). options: handLength,
  // naming ('frethand', 'unity', 'ue5', 'mixamo').
  toGlb(poses, fps, options = {}) {
    const w = this.wasm;
    const naming = NAMINGS.indexOf(options.naming ?? 'frethand');
    if (naming < 0) throw new TypeError(`toGlb: naming ${options.naming}: not one of ${NAMINGS.join(', ')}`);
    const path = '/frethand-take.glb';
    this.#withPoses(poses, (p, frames) => this.heap.withString(path, (s) => this.heap.check(
      w._frethand_tab_write_gltf(this.live('toGlb'), p, frames, fps, options.handLength ?? 0.193, naming, s))));
    const bytes = w.FS.readFile(path);
    w.FS.unlink(path);
    return bytes;
  }

  // The picking (right) hand for this tab (procedural). options: mode ('pick', 'fingers',
  // 'auto': the default), fps (60), handLength (0.193 m).
  picking(options = {}) {
    const mode = PICKING_MODES.indexOf(options.mode ?? 'auto');
    if (mode < 0) throw new TypeError(`picking: mode ${options.mode}: not one of ${PICKING_MODES.join(', ')}`);
    const fps = options.fps ?? 60, handLength = options.handLength ?? 0.193;
    return new Picking(this.heap, this.heap.handle((out) =>
      this.wasm._frethand_picking_create(this.live('picking'), mode, fps, handLength, out)), fps);
  }

  #withPoses(poses, body) {
    if (!(poses instanceof Float32Array) || poses.length % POSE_SIZE)
      throw new TypeError(`poses: a Float32Array of frames x ${POSE_SIZE} values`);
    return this.heap.withBytes(new Uint8Array(poses.buffer, poses.byteOffset, poses.byteLength),
      (p) => body(p, poses.length / POSE_SIZE));
  }

  free() {
    if (this.pointer) this.wasm._frethand_tab_destroy(this.pointer);
    this.pointer = 0;
  }
}

export class Picking extends Handle {
  constructor(heap, pointer, fps) {
    super(heap, pointer);
    this.fps = fps;
    this.mode = PICKING_MODES[this.wasm._frethand_picking_mode_of(pointer)];
    this.frameCount = this.wasm._frethand_picking_frame_count(pointer);
    const floats = POSE_SIZE + ROTATION_FLOATS + PLECTRUM_FLOATS;
    this.out = this.wasm._malloc(4 * floats);
    this.result = { pose: null, rotations: null, plectrum: null };
    this.views = null;
  }

  // Frame k: { pose (31, the picking frame = the engine frame), rotations (21 joints x, y, z, w,
  // engine frame), plectrum (grip x, y, z, tip x, y, z, rotation x, y, z, w; zeros with the
  // fingers) }. The object and its arrays are reused by the next call.
  frame(k) {
    const w = this.wasm, o = this.out;
    this.heap.check(w._frethand_picking_frame(this.live('frame'), k, o, POSE_SIZE, o + 4 * POSE_SIZE,
      ROTATION_FLOATS, o + 4 * (POSE_SIZE + ROTATION_FLOATS), PLECTRUM_FLOATS));
    if (this.views !== w.HEAPF32.buffer) {
      this.views = w.HEAPF32.buffer;
      this.result.pose = this.heap.f32(o, POSE_SIZE);
      this.result.rotations = this.heap.f32(o + 4 * POSE_SIZE, ROTATION_FLOATS);
      this.result.plectrum = this.heap.f32(o + 4 * (POSE_SIZE + ROTATION_FLOATS), PLECTRUM_FLOATS);
    }
    return this.result;
  }

  // Each joint's offset from its parent in the parent's engine frame (21 x 3 floats).
  boneOffsets() {
    return this.offsetsFrom(this.wasm._frethand_picking_bone_offsets);
  }

  free() {
    if (!this.pointer) return;
    this.wasm._frethand_picking_destroy(this.pointer);
    this.wasm._free(this.out);
    this.pointer = 0;
  }
}

export class Synth extends Handle {
  constructor(heap, pointer, fps, handLength) {
    super(heap, pointer);
    this.fps = fps;
    this.handLength = handLength;
    // One output block for every step: pose, rotations, fingertips (floats), then the time.
    const floats = POSE_SIZE + ROTATION_FLOATS + FINGERTIP_FLOATS;
    this.out = this.wasm._malloc(4 * floats + 8 + 4);
    this.timeAt = (this.out + 4 * floats + 7) & ~7;
    this.frame = { time: 0, pose: null, rotations: null, fingertips: null };
    this.views = null;
  }

  // Replaces the notes and tuning with a tab's; start() afterwards.
  schedule(tab) {
    this.heap.check(this.wasm._frethand_synth_schedule_tab(this.live('schedule'), tab.live('schedule')));
  }

  // One note: string 1 (highest) .., fret 0 (open) .., onset and duration in seconds. Before
  // start it joins the piece the planner fingers; while running it is live input.
  scheduleNote(string, fret, onset, duration) {
    this.heap.check(this.wasm._frethand_synth_schedule_note(this.live('scheduleNote'), string, fret, onset, duration));
  }

  // The strings as MIDI notes, string 1 first; drops the notes scheduled so far.
  setTuning(midiNotes) {
    const w = this.wasm;
    const p = w._malloc(4 * Math.max(1, midiNotes.length));
    try {
      w.HEAP32.set(midiNotes, p >> 2);
      this.heap.check(w._frethand_synth_set_tuning(this.live('setTuning'), p, midiNotes.length));
    } finally {
      w._free(p);
    }
  }

  // Frame 0 again, from the paper's initial pose (or `pose`, 31 values): every start replays
  // the notes scheduled before start from the beginning.
  start(pose) {
    const w = this.wasm;
    if (!pose) return this.heap.check(w._frethand_synth_start(this.live('start')));
    const p = w._malloc(4 * POSE_SIZE);
    try {
      w.HEAPF32.set(pose, p >> 2);
      this.heap.check(w._frethand_synth_start_from_pose(this.live('start'), p, pose.length));
    } finally {
      w._free(p);
    }
  }

  // The next frame: { time, pose (31), rotations (21 joints x, y, z, w), fingertips (index ..
  // little x, y, z) } in the engine frame of docs/skeleton.md. The object and its arrays are
  // reused by the next step: copy (slice()) what must outlive it.
  step() {
    const w = this.wasm;
    const o = this.out;
    this.heap.check(w._frethand_synth_step(this.live('step'), o, POSE_SIZE, o + 4 * POSE_SIZE,
      ROTATION_FLOATS, o + 4 * (POSE_SIZE + ROTATION_FLOATS), FINGERTIP_FLOATS, this.timeAt));
    if (this.views !== w.HEAPF32.buffer) { // new views once the heap has grown
      this.views = w.HEAPF32.buffer;
      this.frame.pose = this.heap.f32(o, POSE_SIZE);
      this.frame.rotations = this.heap.f32(o + 4 * POSE_SIZE, ROTATION_FLOATS);
      this.frame.fingertips = this.heap.f32(o + 4 * (POSE_SIZE + ROTATION_FLOATS), FINGERTIP_FLOATS);
    }
    this.frame.time = w.HEAPF64[this.timeAt >> 3];
    return this.frame;
  }

  // Each joint's offset from its parent in the parent's engine frame (21 x 3 floats).
  boneOffsets() {
    return this.offsetsFrom(this.wasm._frethand_synth_bone_offsets);
  }

  free() {
    if (!this.pointer) return;
    this.wasm._frethand_synth_destroy(this.pointer);
    this.wasm._free(this.out);
    this.pointer = 0;
  }
}
