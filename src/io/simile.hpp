// Private to the readers of formats with simile bars ("repeat the previous bar / the previous two
// bars": GP7/8 <SimileMark>, MusicXML <measure-repeat>, alphaTex \simile): which bar a simile bar
// sounds, as alphaTab 1.8.4's player resolves it (MidiFileGenerator._getPlaybackBar), and how
// many notes the copies may add up to.
#pragma once

#include <cstddef>
#include <vector>

namespace frethand::io {

// alphaTab's SimileMark values: a bar that plays the bar before it (simple), or one of the two
// bars of a two-bar sign, each of which plays the bar two before it.
enum class Simile { none = 0, simple = 1, first_of_double = 2, second_of_double = 3 };

// Simile bars copy notes: a hostile file of many simile bars after one huge bar could ask for
// billions; real scores stay far below this.
inline constexpr std::size_t kMaxScoreNotes = std::size_t{1} << 22;

// For each of a staff's bars 0..count-1, the bar whose notes it sounds: itself, or through its
// sign the bar one or two before, or what that bar sounds (a simile bar may repeat a simile bar);
// a sign with no bar to repeat plays its own notes. `mark_of(i)` is the sign of bar i.
template <class MarkOf>
std::vector<std::size_t> simile_sources(std::size_t count, const MarkOf& mark_of) {
  std::vector<std::size_t> source(count);
  for (std::size_t bar = 0; bar < count; ++bar) {
    const Simile mark = mark_of(bar);
    const std::size_t back = mark == Simile::none ? 0 : mark == Simile::simple ? 1 : 2;
    source[bar] = back == 0 || bar < back ? bar : source[bar - back];
  }
  return source;
}

} // namespace frethand::io
