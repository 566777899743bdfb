// `frethand live [options]`: the streaming runtime on live input. Notes arrive one per line on
// standard input, or from a tab played in time (--from FILE); the Synthesizer fingers each one
// as it arrives (plan/live_fingering.hpp), and places a note that has only a pitch on a string
// as it arrives too; the picking hand (live_picking.hpp) plucks the same notes, each once its
// string is known. Every frame goes out as soon as it is computed: a CSV row on standard output
// (the columns of `frethand play -o OUT.csv`), or into -o OUT.
#include "live_view.hpp"
#include "performance.hpp"

#include <frethand/io/export.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/live_picking.hpp>
#include <frethand/perform/procedural.hpp>
#include <frethand/perform/synthesizer.hpp>

#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace frethand;
using namespace frethand::cli;

const char* const kUsage =
    "usage: frethand live [options]          notes on standard input, frames on standard output\n"
    "       frethand live --from FILE [options]\n"
    "  Standard input: one note per line, seconds from the first frame (a word starting with\n"
    "  '#' starts a comment):\n"
    "    TIME STRING FRET DURATION   string 1 = the highest-pitched, fret 0 = an open string;\n"
    "                                with --capo frets count from the capo (0: open under it)\n"
    "    TIME PITCH DURATION         a pitch only: p64 (MIDI) or a name (E4, C#3, Bb2); the live\n"
    "                                planner chooses its string and fret with the fingers\n"
    "  in onset order, each at least the synthesizer's lead (--planning plus the network's\n"
    "  look-ahead) before TIME.\n"
    "  --from FILE        play a tab in any format `frethand notes` reads in time: each note is\n"
    "                     fed the synthesizer's lead before its onset; notes with only a pitch\n"
    "                     (MIDI, MusicXML without TAB) are placed live as they are fed, no\n"
    "                     whole-piece pass (with --tuning, --capo or --reassign every note is)\n"
    "  --hands both|left  both hands (default): the picking hand plucks each note (a pitch-only\n"
    "                     one on the string the fretting hand plays it on); left: the fretting\n"
    "                     hand alone\n"
    "  --picking MODE     pick, fingers or auto (default: as play decides, on the notes that\n"
    "                     arrive before the first frame)\n"
    "  --view             also draw the frames in the browser viewer as they are computed:\n"
    "                     prints its URL (127.0.0.1) on standard error at the first frame; after\n"
    "                     the last frame it keeps serving until Ctrl-C\n"
    "  --port N           the viewer's port (default 0: any free one)\n"
    "  --realtime         pace the frames to the clock (frame k at k / fps s after the start);\n"
    "                     default: as fast as the input allows\n"
    "  -o OUT             the frames into OUT instead of standard output: .csv row by row,\n"
    "                     .bvh, .gltf or .glb at the end\n"
    "  --planning SECONDS how much earlier than the network's look-ahead notes come, so the\n"
    "                     fingering planner sees what follows them (default 1)\n"
    "  --tail SECONDS     frames after the last note ends (default 0.5, as play)\n"
    "  --model PATH       a model file (default: the shipped Baseline)\n"
    "  --no-ik            no IK refinement\n"
    "  --wrist-smoothing SIGMA, --fps N   as in frethand play\n"
    "  --track N, --tempo BPM, --as-written   with --from, as in frethand play\n";

// play's options (model, fps, IK, wrist smoothing, the tab's reading) and live's own.
struct LiveOptions {
  PerformOptions perform;
  std::string from;
  bool realtime = false;
  bool view = false;
  double port = 0; // --view's
  double planning = 1.0;
  double tail = ProceduralOptions{}.tail; // as play
};

bool ends_with(const std::string& s, const char* ext) {
  const std::string e(ext);
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

// Parses the arguments; kExitOk, or the exit code after printing the problem.
int parse_live_options(const Args& args, LiveOptions& opt, bool& help) {
  help = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    int rc = kExitOk;
    double v = 0;
    const auto range = [&](const char* name, double lo, double hi, double& out) {
      if (!(parse_number(args[i + 1], v) && v >= lo && v <= hi)) {
        std::fprintf(stderr, "frethand live: %s must be %g..%g\n", name, lo, hi);
        return kExitUsage;
      }
      out = v;
      ++i;
      return kExitOk;
    };
    if (a == "--help" || a == "-h") {
      help = true;
      return kExitOk;
    } else if (parse_tab_input_option(args, i, "live", opt.perform.input, rc)) {
      if (rc != kExitOk) return rc;
    } else if (a == "--realtime") {
      opt.realtime = true;
    } else if (a == "--view") {
      opt.view = true;
    } else if (a == "--port" && has_value) {
      rc = range("--port", 0, 65535, opt.port);
      if (rc == kExitOk && opt.port != static_cast<int>(opt.port)) {
        std::fputs("frethand live: --port must be a whole number\n", stderr);
        rc = kExitUsage;
      }
    } else if (a == "--no-ik") {
      opt.perform.ik = false;
    } else if (a == "--hands") {
      if (!has_value || (args[i + 1] != "left" && args[i + 1] != "both")) {
        std::fputs("frethand live: --hands takes left or both\n", stderr);
        return kExitUsage;
      }
      opt.perform.both_hands = args[++i] == "both";
    } else if (a == "--picking") {
      if (!has_value || !parse_picking_mode(args[++i], opt.perform.picking)) {
        std::fputs("frethand live: --picking must be pick, fingers or auto\n", stderr);
        return kExitUsage;
      }
    } else if ((a == "--from" || a == "-o" || a == "--model") && has_value) {
      (a == "--from" ? opt.from : a == "-o" ? opt.perform.output : opt.perform.model) = args[++i];
    } else if (a == "--planning" && has_value) {
      rc = range("--planning", 0, 60, opt.planning);
    } else if (a == "--tail" && has_value) {
      rc = range("--tail", 0, 600, opt.tail);
    } else if (a == "--fps" && has_value) {
      rc = range("--fps", 1, 1000, opt.perform.fps);
    } else if (a == "--wrist-smoothing" && has_value) {
      rc = range("--wrist-smoothing", 0, 30, opt.perform.wrist_smoothing);
    } else {
      std::fprintf(stderr, "frethand live: bad argument '%s' (see frethand live --help)\n",
                   a.c_str());
      return kExitUsage;
    }
    if (rc != kExitOk) return rc;
  }
  if (!opt.perform.output.empty() &&
      !(ends_with(opt.perform.output, ".csv") || ends_with(opt.perform.output, ".bvh") ||
        ends_with(opt.perform.output, ".gltf") || ends_with(opt.perform.output, ".glb"))) {
    std::fputs("frethand live: -o OUT must end in .csv, .bvh, .gltf or .glb\n", stderr);
    return kExitUsage;
  }
  return kExitOk;
}

// Lines of standard input, read without blocking past a deadline (for --realtime).
class LineReader {
public:
  // The next line (without its newline) within timeout_ms (-1: as long as it takes); false when
  // none came in time or the input has ended (ended()).
  bool next(std::string& line, int timeout_ms) {
    for (;;) {
      const std::size_t newline = buffer_.find('\n');
      if (newline != std::string::npos || (closed_ && !buffer_.empty())) {
        const std::size_t end = std::min(newline, buffer_.size());
        line.assign(buffer_, 0, end);
        buffer_.erase(0, std::min(end + 1, buffer_.size()));
        return true;
      }
      if (closed_) return false;
      pollfd in{STDIN_FILENO, POLLIN, 0};
      const int ready = ::poll(&in, 1, timeout_ms);
      if (ready < 0 && errno == EINTR) continue;
      if (ready <= 0) return false;
      char chunk[4096];
      const ssize_t got = ::read(STDIN_FILENO, chunk, sizeof chunk);
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0)
        closed_ = true;
      else
        buffer_.append(chunk, static_cast<std::size_t>(got));
    }
  }
  bool ended() const { return closed_ && buffer_.empty(); }

private:
  std::string buffer_;
  bool closed_ = false;
};

// The MIDI pitch of a PITCH field: pN (MIDI N) or a pitch name; -1 for neither.
int parse_pitch(const std::string& word) {
  double midi = 0;
  if (word.size() > 1 && (word[0] == 'p' || word[0] == 'P'))
    return parse_number(word.substr(1), midi) && midi == static_cast<int>(midi) && midi >= 0 &&
                   midi <= 127
               ? static_cast<int>(midi)
               : -1;
  return midi_from_pitch_name(word);
}

// A note line: TIME STRING FRET DURATION (the fret written from the capo at `capo`; the note
// comes back with its fret from the nut, fret_from_nut), or TIME PITCH DURATION (a pitch-only note
// within the guitar's range with the capo at `capo`). nullopt for a blank or comment line; throws
// std::invalid_argument with the problem.
std::optional<Note> parse_note_line(const std::string& text, const Fretboard& board, int capo) {
  // A comment starts at a '#' that begins a word (C#3 is a pitch).
  std::size_t comment = 0;
  while ((comment = text.find('#', comment)) != std::string::npos &&
         !(comment == 0 || std::isspace(static_cast<unsigned char>(text[comment - 1]))))
    ++comment;
  std::istringstream words(text.substr(0, comment));
  std::vector<std::string> w;
  for (std::string word; words >> word;) w.push_back(word);
  if (w.empty()) return std::nullopt;
  if (w.size() != 3 && w.size() != 4)
    throw std::invalid_argument("expected TIME STRING FRET DURATION or TIME PITCH DURATION, got " +
                                std::to_string(w.size()) + " fields");
  double time = 0, string = 0, fret = 0, duration = 0;
  if (!parse_number(w[0], time) || !(time >= 0 && time < 1e7))
    throw std::invalid_argument("TIME '" + w[0] + "' is no time in seconds >= 0");
  if (!parse_number(w.back(), duration) || !(duration > 0 && duration < 1e7))
    throw std::invalid_argument("DURATION '" + w.back() + "' is no duration in seconds > 0");
  Note n;
  n.onset = time;
  n.duration = duration;
  if (w.size() == 3) {
    n.pitch = parse_pitch(w[1]);
    if (n.pitch < 0)
      throw std::invalid_argument("PITCH '" + w[1] +
                                  "' is neither pN (MIDI 0..127) nor a pitch name such as E4");
    const auto [low, high] = std::minmax_element(board.tuning.begin(), board.tuning.end());
    if (n.pitch < *low + capo || n.pitch > *high + board.fret_count)
      throw std::invalid_argument("PITCH '" + w[1] + "' (" + pitch_name(n.pitch) +
                                  ") is outside this guitar's range " + pitch_name(*low + capo) +
                                  ".." + pitch_name(*high + board.fret_count));
    n.string = 0;
    return n;
  }
  if (!parse_number(w[1], string) || string != static_cast<int>(string) || string < 1 ||
      string > board.string_count())
    throw std::invalid_argument("STRING '" + w[1] + "': this guitar has strings 1.." +
                                std::to_string(board.string_count()));
  if (!parse_number(w[2], fret) || fret != static_cast<int>(fret) || fret < 0 ||
      fret > board.fret_count - capo)
    throw std::invalid_argument("FRET '" + w[2] + "': frets are 0.." +
                                std::to_string(board.fret_count - capo) +
                                (capo ? " from the capo" : ""));
  n.string = static_cast<int>(string);
  n.pitch = board.tuning[static_cast<std::size_t>(n.string - 1)] + capo + static_cast<int>(fret);
  n.fret = fret_from_nut(static_cast<int>(fret), capo);
  return n;
}

// Where the frames go: CSV rows as they come (standard output or a .csv), or the poses for a
// .bvh/.gltf/.glb written at the end. With a picking hand the header goes out with the first
// frame, when its mode (its plectrum's columns) is known; without one, at once (header()).
class FrameSink {
public:
  FrameSink(const std::string& output, bool flush_rows) : path_(output), flush_rows_(flush_rows) {
    rows_ = output.empty() || ends_with(output, ".csv");
    if (!output.empty() && rows_) file_.open(output);
  }
  bool ok() { return !rows_ || static_cast<bool>(stream()); }
  // The picking hand's plectrum (hold_plectrum), before the first frame; none: the fretting hand
  // alone.
  void set_picking(const io::PickingTrack& plectrum) { picking_ = plectrum; }
  // A frame of the fretting hand and, with set_picking, `right`: the picking hand's pose, and
  // `forearm`: its forearm.
  void add(const SynthFrame& f, const Fretboard& board, const HandSkeleton& hand, const Pose* right,
           const io::ForearmFrame* forearm) {
    if (!rows_) {
      poses_.push_back(f.pose);
      if (picking_) {
        picking_->poses.push_back(*right);
        picking_->forearm.push_back(*forearm);
      }
      return;
    }
    // Rows keep the latest forearm only: it tells the header there is one.
    if (picking_) picking_->forearm.assign(1, *forearm);
    header();
    io::write_csv_row(stream(), f.time, f.pose, f.goals, f.goal_fingers, board, hand,
                      picking_ ? &*picking_ : nullptr, right, forearm);
    if (flush_rows_) stream().flush();
  }
  void flush() { stream().flush(); }
  // The end: the animation files, or the last rows out. False with a message printed.
  bool finish(double fps, const Score& notes, const Fretboard& board, const HandSkeleton& hand) {
    const io::PickingTrack* right = picking_ ? &*picking_ : nullptr;
    try {
      if (ends_with(path_, ".bvh")) {
        file_.open(path_);
        io::write_bvh(file_, poses_, fps, hand, {}, right);
      } else if (!rows_) {
        io::write_gltf(path_, poses_, fps, notes, board, hand, {}, right);
      } else {
        header(); // no frame at all: the header alone
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "frethand live: %s\n", e.what());
      return false;
    }
    stream().flush();
    if (file_.is_open()) file_.close();
    if (!path_.empty() && !file_) {
      std::fprintf(stderr, "frethand live: cannot write %s\n", path_.c_str());
      return false;
    }
    return true;
  }

  // The CSV header, once (no rows: nothing).
  void header() {
    if (!rows_ || header_written_) return;
    io::write_csv_header(stream(), picking_ ? &*picking_ : nullptr);
    header_written_ = true;
  }

private:
  std::ostream& stream() { return path_.empty() ? std::cout : file_; }
  std::string path_;
  bool flush_rows_, rows_, header_written_ = false;
  std::ofstream file_;
  std::vector<Pose> poses_;
  std::optional<io::PickingTrack> picking_;
};

int run_live(const Args& args) {
  LiveOptions opt;
  bool help = false;
  if (const int rc = parse_live_options(args, opt, help); rc != kExitOk || help) {
    if (help) std::printf("%s%s", kUsage, kPlacementUsage);
    return rc;
  }
  // The tab for --from, read whole (its notes are then fed in time, pitch-only ones placed as
  // they arrive); the guitar it is for.
  const PlacementOptions& placement = opt.perform.input.placement;
  Score tab;
  Fretboard board;
  int capo = placement.capo.value_or(0);
  if (!opt.from.empty()) {
    try {
      tab = in_played_order(read_tab(opt.from, opt.perform.input.read),
                            opt.perform.input.as_written, opt.from);
    } catch (const io::ParseError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return kExitBadInput;
    }
    if (opt.perform.input.read.tempo_bpm > 0) tab.retime_to_bpm(opt.perform.input.read.tempo_bpm);
    if (tab.string_count() < 1 || tab.string_count() > kMaxStrings) {
      std::fprintf(stderr, "%s: %d strings: frethand plays 1..%d\n", opt.from.c_str(),
                   tab.string_count(), kMaxStrings);
      return kExitBadInput;
    }
    // A new tuning or capo, or --reassign: every note is placed from its pitch.
    if (placement.reassign || placement.capo || !placement.tuning.empty())
      for (Note& n : tab.notes)
        if (n.pitch >= 0 && !has(n.techniques, Technique::dead_note) &&
            !has(n.techniques, Technique::harmonic))
          n.string = 0, n.fret = 0, n.finger.reset();
    tab.sort_notes();
    board.tuning = tab.tuning;
    // The tab's own capo places its pitch-only notes unless --capo gives one; its tabbed notes
    // are fed as the hand presses them.
    if (!placement.capo && !tab.notes.empty()) capo = capo_of_track(tab, tab.notes.front().track);
    frets_from_nut(tab);
  }
  if (!placement.tuning.empty()) board.tuning = placement.tuning;
  if (capo >= board.fret_count) {
    std::fprintf(stderr, "frethand live: --capo must be below fret %d\n", board.fret_count);
    return kExitUsage;
  }
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  std::string model_path = opt.perform.model;
  nn::Result<Model> model = load_model(model_path);
  if (!model) return kExitBadInput;
  SynthesizerOptions so = synthesizer_options(opt.perform);
  so.live_planning = opt.planning;
  so.live.capo = capo;
  Synthesizer synth(model.value(), board, hand, so);
  const std::size_t lead = synth.live_lead();
  // Both hands: the picking hand follows the notes as they are scheduled.
  std::optional<LivePicking> picker;
  if (opt.perform.both_hands) {
    PickingOptions po;
    po.mode = opt.perform.picking;
    po.fps = opt.perform.fps;
    picker.emplace(board, hand, po, tab.tempo_map);
  }
  Pose right{};
  RightHandFrame right_seen;

  // --view: the viewer's server on a thread of its own, started at the first frame (when the
  // picking hand's mode is known) and fed every frame.
  std::filesystem::path site;
  std::optional<LiveView> view;
  if (opt.view) {
    site = find_viewer(ViewerRequest{}, "live");
    if (site.empty()) return kExitBadInput;
    view.emplace(hand, opt.perform.fps);
  }

  FrameSink sink(opt.perform.output, opt.realtime || opt.view);
  if (!sink.ok()) {
    std::fprintf(stderr, "frethand live: cannot write %s\n", opt.perform.output.c_str());
    return kExitBadInput;
  }
  if (!picker) sink.header();
  Score received; // every note scheduled, for the first pose and the glTF's markers
  received.tuning = board.tuning;
  std::size_t end_frame = 0, unready = 0, refused = 0;
  bool started = false;
  const auto schedule = [&](const Note& n) {
    // Within the frames a step reads ahead, the hand may not be ready for it.
    if (started &&
        first_frame_at(n.onset, opt.perform.fps) < synth.frame_index() + synth.lookahead_frames())
      ++unready;
    if (!(picker ? picker->schedule(synth, n) : synth.schedule(n))) ++refused;
    received.notes.push_back(n);
    end_frame = std::max(end_frame, frame_count(n.onset + n.duration + opt.tail, opt.perform.fps));
  };

  LineReader reader;
  std::size_t line_number = 0, next_note = 0;
  std::size_t horizon = 0; // standard input: the first frame of the latest note read
  // Standard input without --realtime: notes read ahead wait until the lead reaches them, so
  // they are fed as --from feeds a file's.
  std::vector<Note> waiting;
  bool input_done = false, input_ended = false;
  // One line of standard input; false after printing a bad line's error.
  const auto take_line = [&](const std::string& line) {
    ++line_number;
    try {
      if (const std::optional<Note> n = parse_note_line(line, board, capo)) {
        if (opt.realtime)
          schedule(*n);
        else
          waiting.push_back(*n);
        horizon = std::max(horizon, first_frame_at(n->onset, opt.perform.fps));
      }
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "stdin: line %zu: %s\n", line_number, e.what());
      return false;
    }
    return true;
  };
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  for (std::size_t k = 0;; ++k) {
    const Clock::time_point due =
        t0 + std::chrono::duration_cast<Clock::duration>(
                 std::chrono::duration<double>(static_cast<double>(k) / opt.perform.fps));
    // The notes frame k needs to have seen.
    if (!opt.from.empty()) {
      for (; next_note < tab.notes.size() &&
             first_frame_at(tab.notes[next_note].onset, opt.perform.fps) < k + lead;
           ++next_note)
        schedule(tab.notes[next_note]);
      input_done = next_note == tab.notes.size();
      end_frame = std::max(end_frame, frame_count(tab.end_time() + opt.tail, opt.perform.fps));
      if (opt.realtime) std::this_thread::sleep_until(due);
    } else if (opt.realtime) {
      std::string line;
      for (Clock::time_point now = Clock::now(); !input_done && now < due; now = Clock::now()) {
        const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(due - now);
        if (reader.next(line, static_cast<int>(wait.count()) + 1)) {
          if (!take_line(line)) return kExitBadInput;
        }
        input_done = reader.ended();
      }
      std::this_thread::sleep_until(due);
    } else {
      std::string line;
      while (!input_ended && horizon < k + lead) {
        sink.flush(); // the rows so far are out before waiting for more input
        if (!reader.next(line, -1))
          input_ended = true;
        else if (!take_line(line))
          return kExitBadInput;
      }
      const auto due_now = [&](const Note& n) {
        return first_frame_at(n.onset, opt.perform.fps) < k + lead;
      };
      for (const Note& n : waiting)
        if (due_now(n)) schedule(n);
      waiting.erase(std::remove_if(waiting.begin(), waiting.end(), due_now), waiting.end());
      input_done = input_ended && waiting.empty();
    }
    if (input_done && k >= end_frame) break;
    if (!started) {
      received.sort_notes();
      const Pose first = initial_pose(received, board, hand);
      synth.start(first);
      io::PickingTrack plectrum;
      if (picker) {
        picker->start();
        picker->frame(0, right, &right_seen);
        hold_plectrum(plectrum, right, right_seen);
        sink.set_picking(plectrum);
        std::fprintf(stderr, "picking hand: %s\n", picking_mode_name(picker->mode()));
      }
      if (view) {
        const std::string url = view->start(site, static_cast<int>(opt.port), first, board,
                                            picker ? &plectrum : nullptr, right);
        if (url.empty()) return kExitBadInput;
        std::fprintf(stderr, "frethand live: viewer at %s\n", url.c_str());
      }
      started = true;
    }
    const SynthFrame& f = picker ? picker->step(synth) : synth.step();
    if (!f.network) {
      std::fprintf(stderr, "%s: the network failed at frame %zu (%.3f s): %s\n", model_path.c_str(),
                   k, f.time, f.network.message());
      return kExitBadInput;
    }
    io::ForearmFrame forearm;
    if (picker) {
      picker->frame(k, right, &right_seen);
      forearm = forearm_of(right_seen);
    }
    sink.add(f, board, hand, picker ? &right : nullptr, picker ? &forearm : nullptr);
    if (view) view->publish(f, picker ? &right : nullptr);
  }
  if (unready > 0)
    std::fprintf(stderr,
                 "frethand live: warning: %zu notes came less than %zu frames (%.3f s) before "
                 "their onset, inside the frames the synthesizer had already begun on: their "
                 "fingering was final at once\n",
                 unready, synth.lookahead_frames(),
                 static_cast<double>(synth.lookahead_frames()) / opt.perform.fps);
  if (refused > 0)
    std::fprintf(stderr,
                 "frethand live: warning: %zu notes were not scheduled: more than %zu notes "
                 "sounding or waiting at once\n",
                 refused, so.note_capacity);
  if (picker && picker->dropped() > 0)
    std::fprintf(stderr,
                 "frethand live: warning: %zu notes were not plucked: the picking hand held its "
                 "most notes at once\n",
                 picker->dropped());
  received.sort_notes();
  if (!sink.finish(opt.perform.fps, received, board, hand)) return kExitBadInput;
  if (!opt.perform.output.empty())
    std::fprintf(stderr, "wrote %s: %zu frames at %g fps\n", opt.perform.output.c_str(),
                 synth.frame_index(), opt.perform.fps);
  if (view && started) { // no frame, no viewer
    stop_on_signals();
    std::fprintf(stderr, "frethand live: all %zu frames out; the viewer stays until Ctrl-C\n",
                 synth.frame_index());
    while (!stop_signalled()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return kExitOk;
}

} // namespace

FRETHAND_COMMAND(live, "perform notes as they arrive (standard input or --from FILE in time)",
                 run_live);
