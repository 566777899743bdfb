// Standard guitar tuning, E4 B3 G3 D3 A2 E2 as MIDI notes, string 1 (the highest-pitched) first:
// the default of a Score and a Fretboard, of the readers whose files name none, and of the
// training repertoire; and pitch names, as tunings are written.
#pragma once

#include <array>
#include <cctype>
#include <string>
#include <string_view>

namespace frethand {

inline constexpr std::array<int, 6> kStandardTuning = {64, 59, 55, 50, 45, 40};

// A scientific pitch name as MIDI: "E4" = 64, "c#3", "Bb2", "C-1" = 0 (C4 = 60); -1 for anything
// else or outside MIDI 0..127.
inline int midi_from_pitch_name(std::string_view name) {
  static const int base[] = {9, 11, 0, 2, 4, 5, 7}; // a..g
  if (name.size() < 2) return -1;
  const char letter = static_cast<char>(std::tolower(static_cast<unsigned char>(name[0])));
  if (letter < 'a' || letter > 'g') return -1;
  int pitch_class = base[letter - 'a'];
  std::size_t i = 1;
  if (name[i] == '#')
    ++pitch_class, ++i;
  else if (name[i] == 'b' && i + 1 < name.size())
    --pitch_class, ++i;
  const bool negative = i < name.size() && name[i] == '-';
  if (negative) ++i;
  if (i + 1 != name.size() || !std::isdigit(static_cast<unsigned char>(name[i]))) return -1;
  const int octave = negative ? -(name[i] - '0') : name[i] - '0';
  if (octave < -1) return -1;
  const int midi = (octave + 1) * 12 + pitch_class;
  return midi >= 0 && midi <= 127 ? midi : -1;
}

// The name of a MIDI pitch with sharps: 61 = "C#4".
inline std::string pitch_name(int midi) {
  static const char* const names[12] = {"C",  "C#", "D",  "D#", "E",  "F",
                                        "F#", "G",  "G#", "A",  "A#", "B"};
  const int octave = (midi >= 0 ? midi / 12 : (midi - 11) / 12) - 1;
  return std::string(names[((midi % 12) + 12) % 12]) + std::to_string(octave);
}

} // namespace frethand
