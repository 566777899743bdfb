// Oracle for frethand's played order (plan/played_order.hpp): plays one GP / MusicXML / alphaTex
// file through alphaTab's own MIDI generator, which resolves repeats, alternate endings and
// jumps, and prints what it struck, per stringed track (and MusicXML part without TAB):
//   {"tracks": {"0": [[onset_s, midi_key], ...], ...}, "bars": [master bar index, ...]}
// Ticks become seconds through the tempo events the generator emits, shifted as alphaTab's
// AlphaSynthMidiFileHandler shifts them (a song starting with grace notes moves by tickShift,
// from the moment the generator reports it). "bars" is the order the generator played the
// master bars in.
//
// usage: node midi_dump.mjs FILE
import * as alphaTab from '@coderline/alphatab';
import { loadScore } from './load_score.mjs';

const TICKS_PER_QUARTER = 960;

const path = process.argv[2];
const { bytes, settings, score } = loadScore(path);

// Stringed tracks, and MusicXML parts without a TAB staff, whose pitches frethand reads.
const isMusicXml = /<score-(partwise|timewise)/.test(new TextDecoder().decode(bytes.slice(0, 4096))) || /\.(xml|musicxml|mxl)$/i.test(path);
const stringed = new Set();
for (const track of score.tracks)
  if (track.staves.some((s) => !s.isPercussion && s.isStringed && s.tuning.length > 0) ||
      (isMusicXml && !track.staves.some((s) => s.isStringed) && track.staves.some((s) => !s.isPercussion)))
    stringed.add(track.index);

const notes = [];
const tempos = [];
let tickShift = 0;
const handler = {
  addTickShift(shift) {
    tickShift = shift;
  },
  addTimeSignature() {},
  addRest() {},
  addNote(track, start, length, key) {
    notes.push({ track, tick: start + tickShift, key });
  },
  addControlChange() {},
  addProgramChange() {},
  addTempo(tick, bpm) {
    tempos.push({ tick: tick + tickShift, bpm });
  },
  addBend() {},
  addNoteBend() {},
  finishTrack() {},
};
const generator = new alphaTab.midi.MidiFileGenerator(score, settings, handler);
generator.generate();

tempos.sort((a, b) => a.tick - b.tick);
function seconds(tick) {
  let t = 0;
  let lastTick = 0;
  let bpm = tempos.length ? tempos[0].bpm : 120;
  for (const e of tempos) {
    if (e.tick > tick) break;
    t += ((e.tick - lastTick) / TICKS_PER_QUARTER) * (60 / bpm);
    lastTick = e.tick;
    bpm = e.bpm;
  }
  return t + ((tick - lastTick) / TICKS_PER_QUARTER) * (60 / bpm);
}

const tracks = {};
for (const n of notes) {
  if (!stringed.has(n.track)) continue;
  (tracks[n.track] ??= []).push([seconds(n.tick), n.key]);
}
for (const list of Object.values(tracks)) list.sort((a, b) => a[0] - b[0] || a[1] - b[1]);
const bars = generator.tickLookup.masterBars.map((m) => m.masterBar.index);
process.stdout.write(JSON.stringify({ tracks, bars }) + '\n');
