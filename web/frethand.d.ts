// Types of frethand.mjs: the frethand C ABI (c_api.h) compiled to WebAssembly.

/** A failed call: `status` names the C ABI status, `message` is the library's one line. */
export class FrethandError extends Error {
  readonly status: string;
}

export interface LoadOptions {
  /** The .wasm bytes; otherwise Node reads frethand_wasm.wasm beside frethand.mjs and a browser fetches it. */
  wasmBinary?: Uint8Array | ArrayBuffer;
  /** Where to fetch the .wasm from (default: beside frethand.mjs). */
  wasmUrl?: string | URL;
}

export function loadFrethand(options?: LoadOptions): Promise<Frethand>;

export interface SynthOptions {
  /** Frames per second, 1..1000 (default 60). */
  fps?: number;
  /** Hand length in metres, 0.12..0.26 (default 0.193). */
  handLength?: number;
  /** IK refinement, paper §5.5 (default true; neural only). */
  ik?: boolean;
  /** Notes scheduled and not yet over, at most (default 4096). */
  noteCapacity?: number;
}

export interface ProceduralOptions extends SynthOptions {
  /** Seeds the wrist's drift and the shifts' timing (default 1, as `frethand play`). */
  seed?: number | bigint;
}

export interface ReadTabOptions {
  /** BPM for formats without a tempo (ASCII tab). */
  tempo?: number;
  /** Only this 0-based track; default every stringed track. */
  track?: number;
  /** Each bar once, in written order (default: as played, through repeats and jumps). */
  asWritten?: boolean;
}

export interface Note {
  onset: number;
  duration: number;
  /** 1 = highest-pitched. */
  string: number;
  /** 0 = open string. */
  fret: number;
  /** The file's fretting finger, 0 thumb .. 4 little, or null. */
  finger: number | null;
  track: number;
}

export interface Evaluation {
  precision: number;
  recall: number;
  f1: number;
  microPrecision: number;
  microRecall: number;
  microF1: number;
  /** Metres. */
  maxPenetration: number;
  /** m/s³. */
  wristJerk: number;
  jointLimitViolations: number;
}

export interface Frame {
  /** Seconds: frame k is at k / fps. */
  time: number;
  /** The 31 pose values (docs/architecture.md §3). */
  pose: Float32Array;
  /** 21 joints' local rotations, x y z w each, engine frame (docs/skeleton.md). */
  rotations: Float32Array;
  /** Index..little fingertip pad centres, x y z each, engine frame, metres. */
  fingertips: Float32Array;
}

export class Frethand {
  readonly version: string;
  readonly abiVersion: number;
  loadModel(bytes: Uint8Array | ArrayBuffer): Model;
  createSynth(model: Model, options?: SynthOptions): Synth;
  createProceduralSynth(options?: ProceduralOptions): Synth;
  readTab(bytes: Uint8Array | ArrayBuffer, name: string, options?: ReadTabOptions): Tab;
  frameCount(seconds: number, fps: number): number;
  /** The 21 joints' names, wrist first (the glTF export's node names). */
  jointNames(naming?: 'frethand' | 'unity' | 'ue5' | 'mixamo', hand?: 'fretting' | 'picking'): string[];
}

export class Model {
  free(): void;
}

export class Tab {
  /** By onset, then string. */
  readonly notes: Note[];
  /** MIDI notes, string 1 first. */
  readonly tuning: number[];
  /** End of the last note, seconds. */
  readonly endTime: number;
  /** poses: frames × 31 values as Synth.step writes them. */
  evaluate(poses: Float32Array, fps: number, options?: { handLength?: number }): Evaluation;
  /** The take as binary glTF (`frethand play -o TAKE.glb`). */
  toGlb(poses: Float32Array, fps: number,
        options?: { handLength?: number; naming?: 'frethand' | 'unity' | 'ue5' | 'mixamo' }): Uint8Array;
  /** The picking (right) hand for this tab: procedural, any frame on demand. */
  picking(options?: { mode?: 'pick' | 'fingers' | 'auto'; fps?: number; handLength?: number }): Picking;
  free(): void;
}

export interface PickingFrame {
  /** 31 values in the picking frame, which is the engine frame. */
  pose: Float32Array;
  /** 21 joints' local rotations x, y, z, w (engine frame). */
  rotations: Float32Array;
  /** grip x, y, z, tip x, y, z, rotation x, y, z, w (engine frame); zeros with the fingers. */
  plectrum: Float32Array;
}

export class Picking {
  readonly fps: number;
  /** The mode it plays, auto resolved. */
  readonly mode: 'pick' | 'fingers';
  readonly frameCount: number;
  /** The returned frame and its arrays are overwritten by the next call. */
  frame(k: number): PickingFrame;
  boneOffsets(): Float32Array;
  free(): void;
}

export class Synth {
  readonly fps: number;
  readonly handLength: number;
  schedule(tab: Tab): void;
  scheduleNote(string: number, fret: number, onset: number, duration: number): void;
  setTuning(midiNotes: number[]): void;
  start(pose?: ArrayLike<number>): void;
  /** The returned frame and its arrays are overwritten by the next step. */
  step(): Frame;
  boneOffsets(): Float32Array;
  free(): void;
}
