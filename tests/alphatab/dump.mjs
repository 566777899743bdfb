// Oracle for frethand's tab readers: reads one GP / MusicXML / alphaTex file with alphaTab and
// prints the JSON of `frethand notes FILE --json`. The rules (which notes count, how ticks become
// seconds) follow how alphaTab's own MIDI generator plays the file; they are listed in
// docs/reader_differences.md.
//
// usage: node dump.mjs FILE        (prints JSON; warnings go to stderr)
import * as alphaTab from '@coderline/alphatab';
import { loadScore } from './load_score.mjs';

const TICKS_PER_QUARTER = 960; // alphaTab's MidiUtils.QuarterTime

const path = process.argv[2];
const { bytes, settings, score } = loadScore(path);

const isMusicXml = (() => {
  const head = new TextDecoder().decode(bytes.slice(0, 4096));
  return /<score-(partwise|timewise)/.test(head) || /\.(xml|musicxml|mxl)$/i.test(path);
})();

// Tempo map in ticks, as MidiFileGenerator places its tempo events.
const tempoEvents = [];
{
  let previous = null;
  for (const mb of score.masterBars) {
    const length = mb.calculateDuration();
    if (mb.tempoAutomations.length > 0) {
      for (const a of mb.tempoAutomations) tempoEvents.push({ tick: mb.start + length * a.ratioPosition, bpm: a.value });
    } else if (!previous) {
      tempoEvents.push({ tick: mb.start, bpm: score.tempo });
    }
    previous = mb;
  }
  tempoEvents.sort((a, b) => a.tick - b.tick);
}

// Grace notes on the first beat start before tick 0; alphaTab's player shifts the song (_detectTickShift).
let tickShift = 0;
for (const track of score.tracks)
  for (const staff of track.staves)
    if (staff.bars.length > 0)
      for (const voice of staff.bars[0].voices)
        if (!voice.isEmpty && voice.beats.length > 0) tickShift = Math.min(tickShift, voice.beats[0].playbackStart);
tickShift = -tickShift;

// The player shifts its tempo events with the notes (MidiFileHandler.addTempo adds tickShift).
for (const e of tempoEvents) e.tick += tickShift;

function seconds(tick) {
  let t = 0;
  let lastTick = 0;
  let bpm = tempoEvents.length ? tempoEvents[0].bpm : score.tempo;
  for (const e of tempoEvents) {
    if (e.tick >= tick) break;
    t += ((e.tick - lastTick) / TICKS_PER_QUARTER) * (60 / bpm);
    lastTick = e.tick;
    bpm = e.bpm;
  }
  return t + ((tick - lastTick) / TICKS_PER_QUARTER) * (60 / bpm);
}

function playbackBar(bar) {
  const S = alphaTab.model.SimileMark;
  if (bar.simileMark === S.Simple && bar.previousBar) return playbackBar(bar.previousBar);
  if ((bar.simileMark === S.FirstOfDouble || bar.simileMark === S.SecondOfDouble) && bar.previousBar?.previousBar)
    return playbackBar(bar.previousBar.previousBar);
  return bar;
}

function techniques(note) {
  const t = [];
  if (note.isHammerPullOrigin && note.hammerPullDestination)
    t.push(note.hammerPullDestination.fret >= note.fret ? 'hammer_on' : 'pull_off');
  const SO = alphaTab.model.SlideOutType;
  if (note.slideOutType === SO.Shift) t.push('slide_shift');
  if (note.slideOutType === SO.Legato) t.push('slide_legato');
  if (note.bendType !== alphaTab.model.BendType.None) t.push('bend');
  if (note.vibrato !== alphaTab.model.VibratoType.None) t.push('vibrato');
  if (note.harmonicType !== alphaTab.model.HarmonicType.None) t.push('harmonic');
  if (note.isLetRing) t.push('let_ring');
  if (note.isPalmMute) t.push('palm_mute');
  if (note.beat.graceType !== alphaTab.model.GraceType.None) t.push('grace');
  if (note.isTieOrigin) t.push('tie');
  return t;
}

// MusicXML parts without a TAB staff: frethand reads their pitches (string 0, fret 0).
const pitchOnly = (track) => isMusicXml && !track.staves.some((s) => s.isStringed);

const notes = [];
let tuning = null;
for (const track of score.tracks) {
  for (const staff of track.staves) {
    if (pitchOnly(track) && !staff.isPercussion) {
      for (const bar of staff.bars) {
        const source = playbackBar(bar);
        const barStart = bar.masterBar.start + tickShift;
        for (const voice of source.voices)
          for (const beat of voice.beats) if (!beat.isRest) for (const note of beat.notes) addNote(note, beat, barStart, track, 0, 0);
      }
      continue;
    }
    if (staff.isPercussion || !staff.isStringed || staff.tuning.length === 0) {
      if (staff.bars.some((b) => b.voices.some((v) => v.beats.some((be) => be.notes.length > 0))))
        console.error(`warning: track ${track.index} staff ${staff.index} has notes but no tuning; skipped`);
      continue;
    }
    if (tuning === null) tuning = staff.tuning.slice();
    const strings = staff.tuning.length;
    for (const bar of staff.bars) {
      const source = playbackBar(bar);
      const barStart = bar.masterBar.start + tickShift;
      for (const voice of source.voices) {
        for (const beat of voice.beats) {
          if (beat.isRest) continue;
          for (const note of beat.notes) addNote(note, beat, barStart, track, strings - note.string + 1, note.fret);
        }
      }
    }
  }
}

// pitch: the sounding key without harmonics, as frethand's Note::pitch (string tuning + fret).
function addNote(note, beat, barStart, track, string, fret) {
  if (note.isTieDestination || note.isDead || note.isPercussion) return;
  const start = barStart + beat.playbackStart;
  let end = start + beat.playbackDuration;
  for (let n = note; n.tieDestination; n = n.tieDestination) {
    const b = n.tieDestination.beat;
    end = b.voice.bar.masterBar.start + tickShift + b.playbackStart + b.playbackDuration;
  }
  let finger = note.leftHandFinger >= 0 ? note.leftHandFinger : null;
  // alphaTab#2826: MusicXML <fingering>1</fingering> (index) is read as Thumb.
  if (isMusicXml && finger !== null) finger = finger + 1 <= 4 ? finger + 1 : null;
  const onset = seconds(start);
  // The right hand: the beat's pick stroke, else its brush's direction (as frethand reads them).
  const stroke = beat.pickStroke === alphaTab.model.PickStroke.Up ? "up"
    : beat.pickStroke === alphaTab.model.PickStroke.Down ? "down"
    : beat.brushType === alphaTab.model.BrushType.BrushUp ? "up"
    : beat.brushType === alphaTab.model.BrushType.BrushDown ? "down" : "none";
  notes.push({
    string,
    fret,
    pitch: note.calculateRealValue(true, false),
    onset,
    duration: seconds(end) - onset,
    finger,
    right_finger: note.rightHandFinger >= 0 ? note.rightHandFinger : null,
    pick_stroke: stroke,
    track: track.index,
    techniques: techniques(note),
  });
}

notes.sort((a, b) => a.track - b.track || a.onset - b.onset || a.string - b.string || a.fret - b.fret || a.pitch - b.pitch);
// The same fret on one string at one time written twice is one fretting; keep the longer.
const merged = [];
for (const n of notes) {
  const last = merged[merged.length - 1];
  if (last && last.track === n.track && last.string === n.string && last.fret === n.fret && last.pitch === n.pitch && Math.abs(last.onset - n.onset) < 1e-9) {
    console.error(`warning: duplicate string ${n.string} fret ${n.fret} at ${n.onset}s merged`);
    last.duration = Math.max(last.duration, n.duration);
    continue;
  }
  merged.push(n);
}

process.stdout.write(JSON.stringify({ tuning: tuning ?? [], tempo_bpm: score.tempo, notes: merged }) + '\n');
