// Guitar Pro 3, 4 and 5 (binary): one sequential reader with version switches. The field layout
// is the one alphaTab 1.8.4 (Gp3To5Importer) and PyGuitarPro (docs/pyguitarpro/format.rst)
// describe; where they differ we follow alphaTab, our oracle. Strings in the file count from the
// highest (bit 6 of a beat's string byte = string 1), tunings are stored high to low. Repeats
// and alternate endings are read from the bar headers, GP5's jumps and targets from its table of
// 19 bar numbers (one bar per kind, as alphaTab reads them).
#include "byte_cursor.hpp"
#include "formats.hpp"
#include "gp_model.hpp"

#include <cstring>
#include <set>

namespace frethand::io {
namespace {

using gp::GpBeat;
using gp::GpNote;
using gp::Grace;
using gp::SlideOut;

class Gp3To5Reader {
public:
  Gp3To5Reader(const std::string& path, const Bytes& bytes)
      : in_(path, bytes.data(), bytes.size()) {}

  gp::GpSong read() {
    read_version();
    for (int i = 0; i < (version_ >= 500 ? 9 : 8); ++i) skip_string_int_unused("song information");
    const std::size_t notices = in_.count("notice line count", 5);
    for (std::size_t i = 0; i < notices; ++i) skip_string_int_unused("notice line");
    if (version_ < 500) in_.skip(1, "triplet feel");
    if (version_ >= 400) {
      in_.skip(4, "lyrics track");
      for (int i = 0; i < 5; ++i) {
        in_.skip(4, "lyrics start bar");
        in_.skip(in_.count("lyrics length", 1), "lyrics");
      }
    }
    if (version_ >= 510) in_.skip(19, "RSE master effect");
    if (version_ >= 500) {
      in_.skip(30, "page setup");
      for (int i = 0; i < 11; ++i) skip_string_int_byte("page setup text");
    }
    const std::int32_t tempo = in_.i32("tempo");
    if (version_ >= 510) in_.skip(1, "hide tempo");
    in_.skip(4, "key signature");
    if (version_ >= 400) in_.skip(1, "octave");
    in_.skip(64 * 12, "MIDI channels");
    if (version_ >= 500) read_directions();
    const std::size_t bar_count = in_.count("bar count", 1);
    const std::size_t track_count = in_.count("track count", 98);
    song_.path = in_.path();
    for (std::size_t i = 0; i < bar_count; ++i) read_master_bar(i == 0 && tempo > 0 ? tempo : 0);
    for (const auto& [bar, mark] : directions_)
      if (bar < song_.master_bars.size()) song_.master_bars[bar].marks |= mark;
    for (std::size_t i = 0; i < track_count; ++i) read_track();
    for (std::size_t b = 0; b < bar_count; ++b)
      for (std::size_t t = 0; t < track_count; ++t) read_bar(song_.tracks[t], b);
    // alphaTab adds the song tempo (the first of bar 1) once more at the start of bar 1.
    if (!song_.master_bars.empty()) {
      auto& first = song_.master_bars.front().tempos;
      first.push_back({first.empty() ? 120.0 : first.front().bpm, 0});
    }
    return std::move(song_);
  }

private:
  void read_version() {
    const std::uint8_t n = in_.u8("version");
    const std::string field = in_.text(30, "version");
    const std::string version = field.substr(0, std::min<std::size_t>(n, 30));
    const char* prefix = "FICHIER GUITAR PRO v";
    const std::size_t p = std::strlen(prefix);
    if (version.compare(0, p, prefix) != 0 || version.size() < p + 4 || version[p + 1] != '.')
      fail_at_offset(in_.path(), 1, "not a Guitar Pro 3-5 file (version \"" + version + "\")");
    const auto digit = [&](std::size_t i) {
      const char c = version[i];
      if (c < '0' || c > '9') fail_at_offset(in_.path(), 1, "bad version \"" + version + "\"");
      return c - '0';
    };
    version_ = 100 * digit(p) + 10 * digit(p + 2) + (version.size() > p + 4 ? digit(p + 3) : 0);
    if (version_ < 300 || version_ >= 600)
      fail_at_offset(in_.path(), 1, "unsupported Guitar Pro version \"" + version + "\"");
  }

  // String layouts of the format: "int-unused" = int32 (ignored) + byte length + bytes;
  // "int-byte" = int32 (length + 1) + byte length + bytes.
  void skip_string_int_unused(const char* what) {
    in_.skip(4, what);
    in_.skip(in_.u8(what), what);
  }
  void skip_string_int_byte(const char* what) {
    const std::int64_t n = std::int64_t{in_.i32(what)} - 1;
    in_.skip(1, what);
    if (n < 0) in_.fail(std::string("negative length of ") + what);
    in_.skip(static_cast<std::size_t>(n), what);
  }

  // One 1-based bar number (-1: none) per jump or target, in alphaTab's Direction order except
  // that the targets Coda, Double Coda, Segno, Segno Segno, Fine come first as listed here.
  void read_directions() {
    static const BarMark order[] = {BarMark::coda,
                                    BarMark::double_coda,
                                    BarMark::segno,
                                    BarMark::segno_segno,
                                    BarMark::fine,
                                    BarMark::da_capo,
                                    BarMark::da_capo_al_coda,
                                    BarMark::da_capo_al_double_coda,
                                    BarMark::da_capo_al_fine,
                                    BarMark::dal_segno,
                                    BarMark::dal_segno_al_coda,
                                    BarMark::dal_segno_al_double_coda,
                                    BarMark::dal_segno_al_fine,
                                    BarMark::dal_segno_segno,
                                    BarMark::dal_segno_segno_al_coda,
                                    BarMark::dal_segno_segno_al_double_coda,
                                    BarMark::dal_segno_segno_al_fine,
                                    BarMark::to_coda,
                                    BarMark::to_double_coda};
    for (const BarMark mark : order) {
      const std::int16_t bar = in_.i16("direction bar");
      if (bar >= 1) directions_.push_back({static_cast<std::size_t>(bar - 1), mark});
    }
    in_.skip(4, "directions");
  }

  void read_master_bar(int initial_tempo) {
    gp::GpMasterBar bar;
    if (!song_.master_bars.empty()) {
      bar.numerator = song_.master_bars.back().numerator;
      bar.denominator = song_.master_bars.back().denominator;
    }
    tempo_values_.emplace_back();
    if (initial_tempo > 0) {
      bar.tempos.push_back({static_cast<double>(initial_tempo), 0});
      tempo_values_.back().insert(initial_tempo);
    }
    const std::uint8_t flags = in_.u8("bar flags");
    if (flags & 0x01) bar.numerator = in_.u8("time signature");
    if (flags & 0x02) bar.denominator = in_.u8("time signature");
    bar.repeat_start = (flags & 0x04) != 0;
    // GP5 stores how often the section is played, GP3/4 how often it is repeated.
    if (flags & 0x08) bar.repeat_count = in_.u8("repeat count") + (version_ >= 500 ? 0 : 1);
    if ((flags & 0x10) && version_ < 500) bar.endings = gp3_ending(in_.u8("alternate ending"));
    if (flags & 0x20) {
      skip_string_int_byte("marker");
      in_.skip(4, "marker colour");
    }
    if (flags & 0x40) in_.skip(2, "key signature");
    if (version_ >= 500) {
      if (flags & 0x03) in_.skip(4, "beaming");
      bar.endings = in_.u8("alternate endings");
      in_.skip(2, "triplet feel");
    }
    song_.master_bars.push_back(std::move(bar));
  }

  // GP3/4 number an ending N: it takes the passes 1..N that no earlier ending of its repeat has
  // (alphaTab's reading), so endings 1 and 3 after each other mean passes 1, then 2 and 3.
  std::uint32_t gp3_ending(std::uint8_t number) const {
    std::uint32_t taken = 0;
    for (std::size_t i = song_.master_bars.size(); i-- > 0;) {
      const gp::GpMasterBar& m = song_.master_bars[i];
      if (m.repeat_count > 0 && i + 1 != song_.master_bars.size()) break;
      if (m.repeat_start) break;
      taken |= m.endings;
    }
    std::uint32_t endings = 0;
    for (unsigned pass = 0; pass < 8; ++pass)
      if (number > pass && !(taken & (1u << pass))) endings |= 1u << pass;
    return endings;
  }

  void read_track() {
    gp::GpTrack track;
    gp::GpStaff staff;
    const std::uint8_t flags = in_.u8("track flags");
    staff.percussion = (flags & 0x01) != 0;
    const std::uint8_t name_length = in_.u8("track name");
    track.name = in_.text(40, "track name").substr(0, std::min<std::size_t>(name_length, 40));
    const std::int32_t strings = in_.i32("string count");
    for (int i = 0; i < 7; ++i) {
      const std::int32_t pitch = in_.i32("tuning");
      if (i < strings) staff.tuning.push_back(pitch);
    }
    in_.skip(4 * 4, "MIDI port and channels");
    const std::int32_t capo = in_.i32("capo");
    if (capo < 0 || capo > 36)
      in_.fail("capo at fret " + std::to_string(capo) + ", frets are 0..36");
    staff.capo = capo;
    in_.skip(4, "colour");
    if (version_ >= 500) {
      in_.skip(5 + 4 * 3 + 10 + 2 + 16, "track settings");
      if (version_ >= 510) {
        in_.skip(4, "RSE");
        skip_string_int_byte("RSE effect");
        skip_string_int_byte("RSE effect category");
      }
    }
    track.staves.push_back(std::move(staff));
    song_.tracks.push_back(std::move(track));
  }

  void read_bar(gp::GpTrack& track, std::size_t bar_index) {
    gp::GpStaff& staff = track.staves.front();
    gp::GpBar& bar = staff.bars.emplace_back();
    int voices = 1;
    if (version_ >= 500) {
      in_.skip(1, "bar voices");
      voices = 2;
    }
    for (int v = 0; v < voices; ++v) {
      const std::size_t beats = in_.count("beat count", 3);
      if (beats == 0) continue; // alphaTab adds no voice for it
      gp::GpVoice& voice = bar.voices.emplace_back();
      for (std::size_t i = 0; i < beats; ++i) read_beat(staff, voice, bar_index);
    }
  }

  void read_beat(const gp::GpStaff& staff, gp::GpVoice& voice, std::size_t bar_index) {
    voice.beats.emplace_back();
    // The beat being read stays last: grace beats of its notes are inserted before it.
    const auto beat = [&]() -> GpBeat& { return voice.beats.back(); };
    const std::uint8_t flags = in_.u8("beat flags");
    const int dots = (flags & 0x01) ? 1 : 0;
    if (flags & 0x40) beat().empty = (in_.u8("beat status") & 0x02) == 0;
    const std::int8_t d = in_.i8("beat duration");
    const int denominator = d >= -2 && d <= 4 ? 1 << (d + 2) : 4;
    int tuplet_num = -1, tuplet_den = -1;
    if (flags & 0x20) {
      tuplet_num = in_.i32("tuplet");
      switch (tuplet_num) {
      case 1: tuplet_den = 1; break;
      case 3: tuplet_den = 2; break;
      case 5:
      case 6:
      case 7: tuplet_den = 4; break;
      case 9:
      case 10:
      case 11:
      case 12:
      case 13: tuplet_den = 8; break;
      case 2:
      case 4:
      case 8: break; // alphaTab leaves these without a denominator: no effect
      default: tuplet_num = tuplet_den = 1;
      }
    }
    beat().ticks = gp::note_value_ticks(denominator, dots, tuplet_num, tuplet_den);
    beat().whole = denominator == 1;
    if (flags & 0x02) skip_chord();
    if (flags & 0x04) skip_string_int_unused("beat text");
    bool natural_harmonics = false, artificial_harmonics = false;
    if (flags & 0x08) read_beat_effects(beat(), natural_harmonics, artificial_harmonics);
    if (flags & 0x10) read_mix_table(beat(), bar_index);
    const std::uint8_t strings = in_.u8("beat strings");
    for (int bit = 6; bit >= 0; --bit) {
      const int string_index = 6 - bit; // 0 = highest string
      if (!(strings & (1 << bit)) || string_index >= static_cast<int>(staff.tuning.size()))
        continue;
      read_note(voice, string_index + 1);
      if (natural_harmonics || artificial_harmonics)
        beat().notes.back().techniques |= Technique::harmonic;
    }
    if (version_ >= 500) {
      const std::int16_t flags2 = in_.i16("beat flags");
      if (flags2 & 0x0800) in_.skip(1, "beam break");
    }
  }

  void skip_chord() {
    if (version_ >= 500) {
      in_.skip(17 + 22 + 4 + 4 + 7 * 4 + 1 + 5 + 26, "chord diagram");
      return;
    }
    if (in_.u8("chord format") != 0) {
      if (version_ >= 400)
        in_.skip(16 + 22 + 4 + 4 + 7 * 4 + 1 + 5 + 26, "chord diagram");
      else
        in_.skip(25 + 35 + 4 + 6 * 4 + 36, "chord diagram");
      return;
    }
    skip_string_int_byte("chord name");
    const std::int32_t first_fret = in_.i32("chord first fret");
    if (first_fret > 0) in_.skip((version_ >= 406 ? 7 : 6) * 4, "chord frets");
  }

  void read_beat_effects(GpBeat& beat, bool& natural_harmonics, bool& artificial_harmonics) {
    const std::uint8_t flags = in_.u8("beat effects");
    const std::uint8_t flags2 = version_ >= 400 ? in_.u8("beat effects") : 0;
    if ((version_ < 400 && (flags & 0x01)) || (flags & 0x02)) beat.techniques |= Technique::vibrato;
    if (flags & 0x20) {
      // Tapping, slapping or popping; GP3 follows it with an int (tremolo bar value).
      if (in_.i8("tap/slap/pop") == 1) beat.techniques |= Technique::tapped;
      if (version_ < 400) in_.skip(4, "tremolo bar");
    }
    if (flags2 & 0x04) skip_points("tremolo bar");
    if (flags & 0x40) {
      // The brush (strum) speeds, up and down (GP3-4 write them the other way round): a brush
      // is a stroke in its direction unless a pick stroke says otherwise.
      const std::uint8_t first = in_.u8("stroke"), second = in_.u8("stroke");
      const std::uint8_t up = version_ >= 500 ? first : second;
      const std::uint8_t down = version_ >= 500 ? second : first;
      if (up > 0 || down > 0) beat.pick_stroke = up > 0 ? PickStroke::up : PickStroke::down;
    }
    if (flags2 & 0x02) {
      const std::int8_t stroke = in_.i8("pick stroke"); // 0 none, 1 up, 2 down
      if (stroke == 1) beat.pick_stroke = PickStroke::up;
      if (stroke == 2) beat.pick_stroke = PickStroke::down;
    }
    if (version_ < 400) {
      natural_harmonics = (flags & 0x04) != 0;
      artificial_harmonics = (flags & 0x08) != 0;
    }
  }

  // A bend or tremolo-bar curve: type byte, value int, point count, points of
  // (position 0..60 int, value int with 100 = a whole tone, vibrato byte).
  std::vector<BendPoint> read_points(const char* what) {
    in_.skip(1 + 4, what);
    const std::size_t n = in_.count(what, 9);
    std::vector<BendPoint> points;
    for (std::size_t i = 0; i < n; ++i) {
      const std::int32_t position = in_.i32(what);
      const std::int32_t value = in_.i32(what);
      in_.skip(1, what);
      points.push_back({position / 60.0, value / 50.0});
    }
    return points;
  }
  void skip_points(const char* what) { (void)read_points(what); }

  void read_mix_table(GpBeat& beat, std::size_t bar_index) {
    in_.skip(1, "mix table instrument");
    if (version_ >= 500) in_.skip(16, "mix table RSE");
    int changes = 0; // volume, balance, chorus, reverb, phaser, tremolo: each >= 0 has a duration
    for (int i = 0; i < 6; ++i) changes += in_.i8("mix table") >= 0 ? 1 : 0;
    if (version_ >= 500) skip_string_int_byte("tempo name");
    const std::int32_t tempo = in_.i32("mix table tempo");
    in_.skip(static_cast<std::size_t>(changes), "mix table durations");
    if (tempo >= 0) in_.skip(version_ >= 510 ? 2 : 1, "tempo duration");
    if (version_ >= 400) in_.skip(1, "mix table flags");
    if (version_ >= 500) in_.skip(1, "wah");
    if (version_ >= 510) {
      skip_string_int_byte("RSE effect");
      skip_string_int_byte("RSE effect category");
    }
    if (tempo < 0) return;
    // alphaTab keeps one automation per value and bar (all sit at position 0 while reading).
    auto& tempos = song_.master_bars[bar_index].tempos;
    if (!tempo_values_[bar_index].insert(tempo).second) return;
    beat.tempo_slot = static_cast<int>(tempos.size());
    tempos.push_back({static_cast<double>(tempo), 0});
  }

  void read_note(gp::GpVoice& voice, int string) {
    GpNote note;
    note.string = string;
    const std::uint8_t flags = in_.u8("note flags");
    if (flags & 0x20) {
      const std::uint8_t type = in_.u8("note type");
      note.dead = type == 3;
      note.tie_destination = type == 2;
    }
    if ((flags & 0x01) && version_ < 500) in_.skip(2, "note duration");
    if (flags & 0x10) in_.skip(1, "note dynamic");
    if (flags & 0x20) note.fret = in_.i8("fret");
    if (flags & 0x80) {
      note.finger = in_.i8("left-hand finger");
      note.right_finger = in_.i8("right-hand finger");
    }
    if (version_ >= 500) {
      if (flags & 0x01) in_.skip(8, "note duration percent");
      in_.skip(1, "note flags");
    }
    voice.beats.back().notes.push_back(note);
    if (flags & 0x08) read_note_effects(voice);
  }

  void read_note_effects(gp::GpVoice& voice) {
    const std::uint8_t flags = in_.u8("note effects");
    const std::uint8_t flags2 = version_ >= 400 ? in_.u8("note effects") : 0;
    const auto note = [&]() -> GpNote& { return voice.beats.back().notes.back(); };
    if (flags & 0x01) note().bend = read_points("bend");
    if (flags & 0x10) read_grace(voice);
    if (flags2 & 0x04) in_.skip(1, "tremolo picking");
    if (flags2 & 0x08) {
      read_slide(note());
    } else if (version_ < 400 && (flags & 0x04)) {
      note().slide_out = SlideOut::shift;
    }
    if (flags2 & 0x10) {
      const std::uint8_t type = in_.u8("harmonic");
      if (version_ >= 500 && type == 2) in_.skip(3, "artificial harmonic");
      if (version_ >= 500 && type == 3) in_.skip(1, "tapped harmonic");
      if (version_ >= 500
              ? (type >= 1 && type <= 5)
              : (type == 1 || (type >= 3 && type <= 5) || type == 15 || type == 17 || type == 22))
        note().techniques |= Technique::harmonic;
    }
    if (flags2 & 0x20) in_.skip(2, "trill");
    if (flags & 0x08) note().techniques |= Technique::let_ring;
    note().hopo_origin = (flags & 0x02) != 0;
    if (flags2 & 0x40) note().techniques |= Technique::vibrato;
    if (flags2 & 0x02) note().techniques |= Technique::palm_mute;
  }

  void read_grace(gp::GpVoice& voice) {
    const GpNote& main = voice.beats.back().notes.back();
    GpBeat grace;
    grace.grace = Grace::before_beat;
    GpNote g;
    g.string = main.string;
    g.fret = in_.i8("grace fret");
    in_.skip(1, "grace dynamic");
    const std::int8_t transition = in_.i8("grace transition");
    if (transition == 1) g.slide_out = SlideOut::legato;
    if (transition == 3) g.hopo_origin = true;
    in_.skip(1, "grace duration");
    if (version_ >= 500) {
      const std::uint8_t flags = in_.u8("grace flags");
      g.dead = (flags & 0x01) != 0;
      if (flags & 0x02) grace.grace = Grace::on_beat;
    }
    grace.notes.push_back(g);
    voice.beats.insert(voice.beats.end() - 1, std::move(grace));
  }

  void read_slide(GpNote& note) {
    const std::int8_t type = in_.i8("slide");
    if (version_ >= 500) {
      gp::apply_slide_flags(note, type);
      return;
    }
    switch (type) {
    case 1: note.slide_out = SlideOut::shift; break;
    case 2: note.slide_out = SlideOut::legato; break;
    case 3: note.techniques |= Technique::slide_out_down; break;
    case 4: note.techniques |= Technique::slide_out_up; break;
    case -1: note.techniques |= Technique::slide_in_below; break;
    case -2: note.techniques |= Technique::slide_in_above; break;
    default: break;
    }
  }

  ByteCursor in_;
  int version_ = 0;
  gp::GpSong song_;
  std::vector<std::set<std::int32_t>> tempo_values_;        // per master bar
  std::vector<std::pair<std::size_t, BarMark>> directions_; // (bar, mark) from the GP5 table
};

Score read_gp3_to_5(const std::string& path, const Bytes& bytes) {
  return gp::build_score(Gp3To5Reader(path, bytes).read());
}

} // namespace

Score read_gp3(const std::string& path, const Bytes& bytes, const ReadOptions&) {
  return read_gp3_to_5(path, bytes);
}
Score read_gp4(const std::string& path, const Bytes& bytes, const ReadOptions&) {
  return read_gp3_to_5(path, bytes);
}
Score read_gp5(const std::string& path, const Bytes& bytes, const ReadOptions&) {
  return read_gp3_to_5(path, bytes);
}

} // namespace frethand::io
