// The C ABI of include/frethand/c_api.h over Synthesizer (synthesizer.hpp). Every entry point is
// noexcept: exceptions end in guarded() and become a status plus thread-local text. The error
// text lives in a fixed thread-local buffer, so reporting a failure on the frame path does not
// allocate either.
#include <frethand/c_api.h>
#include <frethand/core/engine_skeleton.hpp>
#include <frethand/eval/metrics.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/picking.hpp>
#include <frethand/perform/procedural.hpp>
#include <frethand/perform/synthesizer.hpp>
#include <frethand/plan/played_order.hpp>
#include <frethand/plan/string_assignment.hpp>
#ifdef FRETHAND_C_HAS_IO
#include <frethand/io/export.hpp>
#include <frethand/io/reader.hpp>
#endif

#include <algorithm>
#include <array>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <vector>

using namespace frethand;

struct frethand_model {
  std::shared_ptr<const Model> model;
};

struct frethand_tab {
  Score score;                   // as played (or as written), notes by onset then string
  std::size_t dropped_notes = 0; // pitch-only notes that found no place on the strings
};

struct frethand_synth {
  std::shared_ptr<const Model> model; // keeps the model alive; null: the procedural performer
  std::uint64_t seed = 1;             // procedural: ProceduralOptions::seed
  frethand_synth_options options{};
  Fretboard board;
  HandSkeleton hand;
  Score score; // the notes the next start plays (and takes its initial pose from, §5.4)
  std::size_t dropped_notes = 0; // of the tab loaded last (frethand_synth_dropped_note_count)
  std::optional<Synthesizer> running;
  // Procedural: the frames performed at start (empty until then) and the next one to play.
  std::vector<Pose> performed;
  std::size_t next_frame = 0;
  // Last frame's engine-frame rotations (x, y, z, w), for sign continuity.
  std::array<std::array<float, 4>, kJointCount> last_rotation{};
  bool has_last = false;
};

struct frethand_picking {
  Fretboard board;
  HandSkeleton hand;
  std::optional<PickingHand> picker; // reads board and hand: built in place after them
  std::array<std::array<float, 4>, kJointCount> last_rotation{};
  bool has_last = false;
};

// The header's sizes are the library's (hand.hpp, goals.hpp).
static_assert(FRETHAND_PICKING_PICK == static_cast<int>(PickingMode::pick) &&
              FRETHAND_PICKING_FINGERS == static_cast<int>(PickingMode::fingers) &&
              FRETHAND_PICKING_AUTO == static_cast<int>(PickingMode::automatic));
static_assert(FRETHAND_POSE_SIZE == kPoseSize && FRETHAND_JOINT_COUNT == kJointCount &&
              FRETHAND_FINGERTIP_FLOATS == kFingertipCoords && FRETHAND_MAX_STRINGS == kMaxStrings);

namespace {

thread_local char last_error_text[512] = "";

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
frethand_status
fail(frethand_status status, const char* format, ...) noexcept {
  va_list args;
  va_start(args, format);
  std::vsnprintf(last_error_text, sizeof last_error_text, format, args);
  va_end(args);
  return status;
}

template <class Body> frethand_status guarded(const char* where, Body&& body) noexcept {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    return fail(FRETHAND_ERROR_OUT_OF_MEMORY, "%s: out of memory", where);
#ifdef FRETHAND_C_HAS_IO
  } catch (const io::ParseError& e) {
    return fail(FRETHAND_ERROR_BAD_TAB, "%s", e.what());
#endif
  } catch (const std::exception& e) {
    return fail(FRETHAND_ERROR_INTERNAL, "%s: %s", where, e.what());
  } catch (...) {
    return fail(FRETHAND_ERROR_INTERNAL, "%s: unknown exception", where);
  }
}

frethand_status null_argument(const char* where, const char* name) noexcept {
  return fail(FRETHAND_ERROR_NULL_ARGUMENT, "%s: %s is NULL", where, name);
}

// A non-NULL output of `count` floats must hold `need`.
bool too_small(const void* out, size_t count, size_t need) { return out && count < need; }
frethand_status buffer_size(const char* where, const char* name, size_t count,
                            size_t need) noexcept {
  return fail(FRETHAND_ERROR_BUFFER_SIZE, "%s: %s holds %zu floats, needs %zu", where, name, count,
              need);
}

frethand_status loaded(nn::Result<Model> result, const char* what, frethand_model** out) {
  if (!result) {
    const nn::Error& e = result.error();
    const frethand_status s = e.code == nn::Errc::io ? FRETHAND_ERROR_IO : FRETHAND_ERROR_BAD_MODEL;
    // File errors name the file already.
    if (e.message.find(what) != std::string::npos) return fail(s, "%s", e.message.c_str());
    return fail(s, "%s: %s", what, e.message.c_str());
  }
  auto handle = std::make_unique<frethand_model>();
  handle->model = std::make_shared<const Model>(std::move(result).value());
  *out = handle.release();
  return FRETHAND_OK;
}

bool valid_options(const frethand_synth_options& o) {
  return o.fps >= 1 && o.fps <= 1000 && o.hand_length >= 0.12 && o.hand_length <= 0.26 &&
         o.note_capacity >= 1 && o.note_capacity <= (1u << 20);
}

// The engine frame of engine_skeleton.hpp: p' = M p, R' = M R M with M = diag(1, 1, -1); for a
// quaternion (w, x, y, z) M R M is (w, -x, -y, z) (the axis becomes -M a). q and -q are the same
// rotation; the sign nearest the previous frame's keeps engines' interpolation on the short arc
// (as the glTF exporter does, docs/skeleton.md §5).
// The picking hand's rotations are in the engine frame already (mirror = false).
void engine_quaternion(const Quat& q, std::array<float, 4>& last, bool has_last, float* xyzw,
                       bool mirror = true) {
  const float sign = mirror ? -1.0f : 1.0f;
  std::array<float, 4> e = {sign * static_cast<float>(q.x), sign * static_cast<float>(q.y),
                            static_cast<float>(q.z), static_cast<float>(q.w)};
  if (has_last && e[0] * last[0] + e[1] * last[1] + e[2] * last[2] + e[3] * last[3] < 0)
    for (float& v : e) v = -v;
  last = e;
  std::copy(e.begin(), e.end(), xyzw);
}
void engine_point(const Vec3& p, float* xyz) {
  const Vec3 e = mirror_to_engine(p);
  for (int i = 0; i < 3; ++i) xyz[i] = static_cast<float>(e[i]);
}

bool started(const frethand_synth& s) { return s.running || !s.performed.empty(); }

void sort_by_onset(Score& score) {
  const auto by_onset = [](const Note& a, const Note& b) {
    return std::tie(a.onset, a.string) < std::tie(b.onset, b.string);
  };
  if (!std::is_sorted(score.notes.begin(), score.notes.end(), by_onset)) score.sort_notes();
}

// The procedural performer plays the whole score now; step replays its frames.
void start_procedural(frethand_synth& s) {
  ProceduralOptions po;
  po.fps = s.options.fps;
  po.seed = s.seed;
  s.performed = perform_procedural(s.score, s.board, s.hand, po).poses;
  if (s.performed.empty()) s.performed.push_back(initial_pose(s.score, s.board, s.hand));
  s.next_frame = 0;
  s.has_last = false;
}

// Builds the hand from synth->score and starts it from `initial` (or the §5.4 initial pose).
void start(frethand_synth& s, const Pose* initial) {
  sort_by_onset(s.score);
  if (!s.model) return start_procedural(s);
  SynthesizerOptions so;
  so.fps = s.options.fps;
  so.ik = s.options.ik != 0;
  so.note_capacity = std::max<std::size_t>(s.options.note_capacity, s.score.notes.size() + 1);
  s.running.reset();
  s.running.emplace(*s.model, s.board, s.hand, so);
  s.running->schedule(s.score); // the notes were checked when they were scheduled or read
  s.running->start(initial ? *initial : initial_pose(s.score, s.board, s.hand));
  s.has_last = false;
}

// The step outputs of one frame (each may be NULL), in the engine frame.
void write_frame(frethand_synth& s, const Pose& p, const std::array<Quat, kJointCount>& local,
                 const std::array<Vec3, kFingerCount>& tips, float* pose, float* rotations,
                 float* fingertips) {
  if (pose)
    for (int i = 0; i < kPoseSize; ++i) pose[i] = static_cast<float>(p[i]);
  float ignored[4];
  for (int j = 0; j < kJointCount; ++j) // tracked even when not wanted: signs stay continuous
    engine_quaternion(local[j], s.last_rotation[j], s.has_last,
                      rotations ? rotations + 4 * j : ignored);
  s.has_last = true;
  if (fingertips)
    for (int k = 0; k < kFingerCount; ++k) engine_point(tips[k], fingertips + 3 * k);
}

// Procedural frames are computed at start; a step is their kinematics (no allocation).
frethand_status step_procedural(frethand_synth& s, float* pose, float* rotations, float* fingertips,
                                double* time) {
  const Pose& p = s.performed[std::min(s.next_frame, s.performed.size() - 1)];
  const HandFrames frames = forward_kinematics(s.hand, p);
  std::array<Quat, kJointCount> local;
  for (int j = 0; j < kJointCount; ++j) local[j] = matrix_to_quat(frames.local_rotation[j]);
  std::array<Vec3, kFingerCount> tips;
  for (int f = 1; f <= kFingerCount; ++f) tips[f - 1] = frames.position[fingertip_joint(f)];
  write_frame(s, p, local, tips, pose, rotations, fingertips);
  if (time) *time = static_cast<double>(s.next_frame) / s.options.fps;
  ++s.next_frame;
  return FRETHAND_OK;
}

// Checks a score read for playing, as the CLI does: every note on a string, 1..8 strings.
frethand_status check_playable(const Score& score, const char* name) {
  if (const std::size_t untabbed = score.notes_without_tab())
    return fail(FRETHAND_ERROR_BAD_TAB, "%s: %zu notes have a pitch but no string/fret", name,
                untabbed);
  if (score.string_count() < 1 || score.string_count() > FRETHAND_MAX_STRINGS)
    return fail(FRETHAND_ERROR_BAD_TAB, "%s: %d strings: frethand plays 1..%d", name,
                score.string_count(), FRETHAND_MAX_STRINGS);
  return FRETHAND_OK;
}

frethand_status check_read_options(const char* where, double tempo_bpm, int32_t track,
                                   uint32_t flags) {
  if (!(tempo_bpm == 0 || (tempo_bpm >= 1 && tempo_bpm <= 2000)) || track < -1)
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT,
                "%s: tempo_bpm must be 0 or 1..2000 and track -1 or a track index", where);
  if (flags & ~static_cast<uint32_t>(FRETHAND_LOAD_AS_WRITTEN))
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT, "%s: unknown flags 0x%x", where,
                static_cast<unsigned>(flags));
  return FRETHAND_OK;
}

#ifdef FRETHAND_C_HAS_IO
// A read score in the order the flags ask for, checked; throws ParseError as the readers do.
// Notes with only a pitch are placed on strings as the CLI places them (string_assignment.hpp);
// `dropped` counts those that found no place, as a library cannot print the CLI's warnings.
// Frets come out from the nut, as the hand presses them (frets_from_nut).
frethand_status read_tab(const char* name, const std::vector<std::uint8_t>* bytes, double tempo_bpm,
                         int32_t track, uint32_t flags, Score& out, std::size_t& dropped) {
  io::ReadOptions read;
  read.track = track;
  read.tempo_bpm = tempo_bpm;
  Score score = bytes ? io::read_score_from_bytes(name, *bytes, read) : io::read_score(name, read);
  dropped = 0;
  if (score.notes_without_tab()) {
    try {
      dropped = assign_strings(score).dropped.size();
    } catch (const std::invalid_argument& e) { // a track of more strings than are placed
      return fail(FRETHAND_ERROR_BAD_TAB, "%s: %s", name, e.what());
    }
  }
  frets_from_nut(score);
  // A library cannot print the unrolling's warnings; the jumps they name are not taken.
  if (!(flags & FRETHAND_LOAD_AS_WRITTEN)) score = played_order(score);
  if (const frethand_status s = check_playable(score, name)) return s;
  sort_by_onset(score);
  out = std::move(score);
  return FRETHAND_OK;
}
#endif

void replace_score(frethand_synth& s, const Score& score) {
  s.board.tuning = score.tuning;
  s.score = score;
  s.running.reset();
  s.performed.clear();
}

// Poses as frethand_synth_step writes them (floats), for the evaluation and the exporters.
std::vector<Pose> poses_from_floats(const float* poses, size_t frames) {
  std::vector<Pose> out(frames);
  for (size_t k = 0; k < frames; ++k)
    for (int i = 0; i < kPoseSize; ++i) out[k][i] = poses[k * kPoseSize + i];
  return out;
}

frethand_status check_take(const char* where, const frethand_tab* tab, const float* poses,
                           size_t frames, double fps, double hand_length) {
  if (!tab) return null_argument(where, "tab");
  if (!poses) return null_argument(where, "poses");
  if (frames == 0 || !(fps >= 1 && fps <= 1000) || !(hand_length >= 0.12 && hand_length <= 0.26))
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT,
                "%s: needs at least one frame, fps 1..1000 and hand_length 0.12..0.26 m", where);
  return FRETHAND_OK;
}

// A synthesizer over `model`, or the procedural performer when it is null.
frethand_status create_synth(const char* where, std::shared_ptr<const Model> model,
                             const frethand_synth_options* options, std::uint64_t seed,
                             frethand_synth** out) {
  if (!out) return null_argument(where, "out");
  frethand_synth_options o;
  frethand_synth_options_default(&o);
  if (options) o = *options;
  if (!valid_options(o))
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT,
                "%s: options out of range (fps 1..1000, hand_length 0.12..0.26 m, note_capacity "
                "1..1048576)",
                where);
  return guarded(where, [&] {
    auto s = std::make_unique<frethand_synth>();
    s->model = std::move(model);
    s->options = o;
    s->seed = seed;
    s->hand = HandSkeleton::from_hand_length(o.hand_length);
    *out = s.release();
    return FRETHAND_OK;
  });
}

// The model options of frethand_model_load_*_with's flags; false where a bit names no flag.
bool load_options(uint32_t flags, ModelOptions& options) {
  if (flags & ~uint32_t{FRETHAND_MODEL_HALF_WEIGHTS}) return false;
  options.weights =
      flags & FRETHAND_MODEL_HALF_WEIGHTS ? nn::WeightStorage::f16 : nn::WeightStorage::f32;
  return true;
}
frethand_status bad_flags(const char* where, uint32_t flags) {
  return fail(FRETHAND_ERROR_INVALID_ARGUMENT, "%s: flags 0x%x name no load flag", where,
              static_cast<unsigned>(flags));
}

frethand_status load_file(const char* where, const char* path, uint32_t flags,
                          frethand_model** out) {
  if (!path) return null_argument(where, "path");
  if (!out) return null_argument(where, "out");
  ModelOptions options;
  if (!load_options(flags, options)) return bad_flags(where, flags);
  return guarded(where, [&] { return loaded(Model::load(std::string(path), options), path, out); });
}

frethand_status load_memory(const char* where, const void* data, size_t size, uint32_t flags,
                            frethand_model** out) {
  if (!data && size) return null_argument(where, "data");
  if (!out) return null_argument(where, "out");
  ModelOptions options;
  if (!load_options(flags, options)) return bad_flags(where, flags);
  return guarded(where,
                 [&] { return loaded(Model::load(data, size, options), "model bytes", out); });
}

} // namespace

extern "C" {

const char* frethand_version(void) { return FRETHAND_VERSION_STRING; }
int frethand_abi_version(void) { return FRETHAND_C_ABI_VERSION; }
const char* frethand_last_error(void) { return last_error_text; }

const char* frethand_status_name(int status) {
  switch (status) {
  case FRETHAND_OK: return "FRETHAND_OK";
  case FRETHAND_ERROR_NULL_ARGUMENT: return "FRETHAND_ERROR_NULL_ARGUMENT";
  case FRETHAND_ERROR_INVALID_ARGUMENT: return "FRETHAND_ERROR_INVALID_ARGUMENT";
  case FRETHAND_ERROR_BUFFER_SIZE: return "FRETHAND_ERROR_BUFFER_SIZE";
  case FRETHAND_ERROR_IO: return "FRETHAND_ERROR_IO";
  case FRETHAND_ERROR_BAD_MODEL: return "FRETHAND_ERROR_BAD_MODEL";
  case FRETHAND_ERROR_BAD_TAB: return "FRETHAND_ERROR_BAD_TAB";
  case FRETHAND_ERROR_STATE: return "FRETHAND_ERROR_STATE";
  case FRETHAND_ERROR_CAPACITY: return "FRETHAND_ERROR_CAPACITY";
  case FRETHAND_ERROR_OUT_OF_MEMORY: return "FRETHAND_ERROR_OUT_OF_MEMORY";
  case FRETHAND_ERROR_UNSUPPORTED: return "FRETHAND_ERROR_UNSUPPORTED";
  case FRETHAND_ERROR_INTERNAL: return "FRETHAND_ERROR_INTERNAL";
  case FRETHAND_ERROR_NETWORK: return "FRETHAND_ERROR_NETWORK";
  }
  return "unknown status";
}

frethand_status frethand_model_load_file(const char* path, frethand_model** out) {
  return load_file("frethand_model_load_file", path, 0, out);
}
frethand_status frethand_model_load_file_with(const char* path, uint32_t flags,
                                              frethand_model** out) {
  return load_file("frethand_model_load_file_with", path, flags, out);
}
frethand_status frethand_model_load_memory(const void* data, size_t size, frethand_model** out) {
  return load_memory("frethand_model_load_memory", data, size, 0, out);
}
frethand_status frethand_model_load_memory_with(const void* data, size_t size, uint32_t flags,
                                                frethand_model** out) {
  return load_memory("frethand_model_load_memory_with", data, size, flags, out);
}

void frethand_model_destroy(frethand_model* model) { delete model; }

void frethand_synth_options_default(frethand_synth_options* options) {
  if (!options) return;
  const SynthesizerOptions defaults;
  options->fps = defaults.fps;
  options->hand_length = HandSkeleton{}.hand_length;
  options->ik = defaults.ik;
  options->note_capacity = static_cast<uint32_t>(defaults.note_capacity);
}

frethand_status frethand_synth_create(const frethand_model* model,
                                      const frethand_synth_options* options, frethand_synth** out) {
  constexpr const char* where = "frethand_synth_create";
  if (!model) return null_argument(where, "model");
  return create_synth(where, model->model, options, 1, out);
}

frethand_status frethand_synth_create_procedural(const frethand_synth_options* options,
                                                 uint64_t seed, frethand_synth** out) {
  return create_synth("frethand_synth_create_procedural", nullptr, options, seed, out);
}

void frethand_synth_destroy(frethand_synth* synth) { delete synth; }

frethand_status frethand_synth_set_tuning(frethand_synth* synth, const int32_t* midi_notes,
                                          size_t count) {
  constexpr const char* where = "frethand_synth_set_tuning";
  if (!synth) return null_argument(where, "synth");
  if (!midi_notes) return null_argument(where, "midi_notes");
  if (count < 1 || count > FRETHAND_MAX_STRINGS)
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT, "%s: %zu strings, allowed 1..%d", where, count,
                FRETHAND_MAX_STRINGS);
  for (size_t i = 0; i < count; ++i)
    if (midi_notes[i] < 0 || midi_notes[i] > 127)
      return fail(FRETHAND_ERROR_INVALID_ARGUMENT, "%s: string %zu has MIDI note %d (0..127)",
                  where, i + 1, static_cast<int>(midi_notes[i]));
  return guarded(where, [&] {
    synth->board.tuning.assign(midi_notes, midi_notes + count);
    synth->score = Score{};
    synth->score.tuning = synth->board.tuning;
    synth->running.reset();
    synth->performed.clear();
    return FRETHAND_OK;
  });
}

frethand_status frethand_synth_schedule_note(frethand_synth* synth, int32_t string, int32_t fret,
                                             double onset, double duration) {
  constexpr const char* where = "frethand_synth_schedule_note";
  if (!synth) return null_argument(where, "synth");
  if (string < 1 || string > synth->board.string_count())
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT, "%s: string %d, this guitar has 1..%d", where,
                static_cast<int>(string), synth->board.string_count());
  if (fret < 0 || fret > synth->board.fret_count)
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT, "%s: fret %d, allowed 0..%d", where,
                static_cast<int>(fret), synth->board.fret_count);
  if (!(std::isfinite(onset) && std::isfinite(duration) && duration > 0))
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT,
                "%s: onset and duration must be finite and the duration > 0", where);
  Note n;
  n.string = string;
  n.fret = fret;
  n.onset = onset;
  n.duration = duration;
  if (!synth->model && started(*synth))
    return fail(FRETHAND_ERROR_STATE,
                "%s: the procedural performer plays the notes scheduled before start", where);
  if (synth->running) // live: into the running hand's fixed-size buffer, no allocation
    return synth->running->schedule(n)
               ? FRETHAND_OK
               : fail(FRETHAND_ERROR_CAPACITY, "%s: %u notes are already scheduled", where,
                      static_cast<unsigned>(synth->options.note_capacity));
  return guarded(where, [&] {
    synth->score.notes.push_back(n);
    return FRETHAND_OK;
  });
}

frethand_status frethand_synth_schedule_pitch(frethand_synth* synth, int32_t pitch, double onset,
                                              double duration) {
  constexpr const char* where = "frethand_synth_schedule_pitch";
  if (!synth) return null_argument(where, "synth");
  if (pitch < 0 || pitch > 127)
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT, "%s: pitch %d, MIDI is 0..127", where,
                static_cast<int>(pitch));
  if (!(std::isfinite(onset) && std::isfinite(duration) && duration > 0))
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT,
                "%s: onset and duration must be finite and the duration > 0", where);
  if (!synth->running)
    return fail(FRETHAND_ERROR_STATE, "%s: pitch-only notes are live input: start first", where);
  Note n;
  n.string = 0;
  n.pitch = pitch;
  n.onset = onset;
  n.duration = duration;
  return synth->running->schedule(n)
             ? FRETHAND_OK
             : fail(FRETHAND_ERROR_CAPACITY, "%s: %u notes are already scheduled", where,
                    static_cast<unsigned>(synth->options.note_capacity));
}

namespace {
frethand_status load_tab(const char* where, frethand_synth* synth, const char* path,
                         double tempo_bpm, int32_t track, uint32_t flags, double* end_time) {
  if (!synth) return null_argument(where, "synth");
  if (!path) return null_argument(where, "path");
#ifdef FRETHAND_C_HAS_IO
  if (const frethand_status s = check_read_options(where, tempo_bpm, track, flags)) return s;
  if (std::FILE* f = std::fopen(path, "rb"))
    std::fclose(f);
  else
    return fail(FRETHAND_ERROR_IO, "%s: cannot open %s: %s", where, path, std::strerror(errno));
  return guarded(where, [&] {
    Score score;
    std::size_t dropped = 0;
    if (const frethand_status s = read_tab(path, nullptr, tempo_bpm, track, flags, score, dropped))
      return s;
    replace_score(*synth, score);
    synth->dropped_notes = dropped;
    if (end_time) *end_time = synth->score.end_time();
    return FRETHAND_OK;
  });
#else
  (void)tempo_bpm, (void)track, (void)flags, (void)end_time;
  return fail(FRETHAND_ERROR_UNSUPPORTED, "%s: built without the tab readers", where);
#endif
}
} // namespace

frethand_status frethand_synth_load_tab(frethand_synth* synth, const char* path, double tempo_bpm,
                                        int32_t track, double* end_time) {
  return load_tab("frethand_synth_load_tab", synth, path, tempo_bpm, track, 0, end_time);
}

frethand_status frethand_synth_load_tab_with(frethand_synth* synth, const char* path,
                                             double tempo_bpm, int32_t track, uint32_t flags,
                                             double* end_time) {
  return load_tab("frethand_synth_load_tab_with", synth, path, tempo_bpm, track, flags, end_time);
}

frethand_status frethand_synth_start(frethand_synth* synth) {
  constexpr const char* where = "frethand_synth_start";
  if (!synth) return null_argument(where, "synth");
  return guarded(where, [&] {
    start(*synth, nullptr);
    return FRETHAND_OK;
  });
}

frethand_status frethand_synth_start_from_pose(frethand_synth* synth, const float* pose,
                                               size_t count) {
  constexpr const char* where = "frethand_synth_start_from_pose";
  if (!synth) return null_argument(where, "synth");
  if (!pose) return null_argument(where, "pose");
  if (!synth->model)
    return fail(FRETHAND_ERROR_STATE, "%s: the procedural performer chooses its own first pose",
                where);
  if (count != FRETHAND_POSE_SIZE)
    return fail(FRETHAND_ERROR_BUFFER_SIZE, "%s: pose has %zu floats, must be %d", where, count,
                FRETHAND_POSE_SIZE);
  Pose initial;
  for (int i = 0; i < kPoseSize; ++i) initial[i] = pose[i];
  return guarded(where, [&] {
    start(*synth, &initial);
    return FRETHAND_OK;
  });
}

frethand_status frethand_synth_step(frethand_synth* synth, float* pose, size_t pose_count,
                                    float* rotations, size_t rotation_count, float* fingertips,
                                    size_t fingertip_count, double* time) {
  constexpr const char* where = "frethand_synth_step";
  if (!synth) return null_argument(where, "synth");
  if (too_small(pose, pose_count, FRETHAND_POSE_SIZE))
    return buffer_size(where, "pose", pose_count, FRETHAND_POSE_SIZE);
  if (too_small(rotations, rotation_count, FRETHAND_ROTATION_FLOATS))
    return buffer_size(where, "rotations", rotation_count, FRETHAND_ROTATION_FLOATS);
  if (too_small(fingertips, fingertip_count, FRETHAND_FINGERTIP_FLOATS))
    return buffer_size(where, "fingertips", fingertip_count, FRETHAND_FINGERTIP_FLOATS);
  if (!started(*synth))
    return fail(FRETHAND_ERROR_STATE, "%s: not started (frethand_synth_start)", where);
  if (!synth->model) return step_procedural(*synth, pose, rotations, fingertips, time);
  // Synthesizer::step never throws: no try block here, which under WebAssembly's JavaScript
  // exceptions would route every call inside the frame through the JavaScript host.
  const SynthFrame& f = synth->running->step();
  if (!f.network)
    return fail(FRETHAND_ERROR_NETWORK,
                "%s: frame %zu (%.3f s): %s; the hand holds its previous pose", where,
                synth->running->frame_index() - 1, f.time, f.network.message());
  write_frame(*synth, f.pose, f.local_rotation, f.fingertip, pose, rotations, fingertips);
  if (time) *time = f.time;
  return FRETHAND_OK;
}

frethand_status frethand_tab_read_memory(const void* data, size_t size, const char* name,
                                         double tempo_bpm, int32_t track, uint32_t flags,
                                         frethand_tab** out) {
  constexpr const char* where = "frethand_tab_read_memory";
  if (!data && size) return null_argument(where, "data");
  if (!name) return null_argument(where, "name");
  if (!out) return null_argument(where, "out");
#ifdef FRETHAND_C_HAS_IO
  if (const frethand_status s = check_read_options(where, tempo_bpm, track, flags)) return s;
  return guarded(where, [&] {
    const auto* first = static_cast<const std::uint8_t*>(data);
    const std::vector<std::uint8_t> bytes(first, first + size);
    auto tab = std::make_unique<frethand_tab>();
    if (const frethand_status s =
            read_tab(name, &bytes, tempo_bpm, track, flags, tab->score, tab->dropped_notes))
      return s;
    *out = tab.release();
    return FRETHAND_OK;
  });
#else
  (void)tempo_bpm, (void)track, (void)flags;
  return fail(FRETHAND_ERROR_UNSUPPORTED, "%s: built without the tab readers", where);
#endif
}

void frethand_tab_destroy(frethand_tab* tab) { delete tab; }

size_t frethand_tab_note_count(const frethand_tab* tab) {
  return tab ? tab->score.notes.size() : 0;
}

frethand_status frethand_tab_notes(const frethand_tab* tab, frethand_note* notes, size_t count) {
  constexpr const char* where = "frethand_tab_notes";
  if (!tab) return null_argument(where, "tab");
  if (!notes && !tab->score.notes.empty()) return null_argument(where, "notes");
  if (count < tab->score.notes.size())
    return fail(FRETHAND_ERROR_BUFFER_SIZE, "%s: notes holds %zu notes, needs %zu", where, count,
                tab->score.notes.size());
  for (size_t i = 0; i < tab->score.notes.size(); ++i) {
    const Note& n = tab->score.notes[i];
    notes[i] = frethand_note{n.onset, n.duration, n.string, n.fret, n.finger.value_or(-1), n.track};
  }
  return FRETHAND_OK;
}

double frethand_tab_end_time(const frethand_tab* tab) { return tab ? tab->score.end_time() : 0; }

size_t frethand_tab_tuning(const frethand_tab* tab, int32_t* midi_notes, size_t count) {
  if (!tab) return 0;
  const std::vector<int>& tuning = tab->score.tuning;
  for (size_t i = 0; midi_notes && i < std::min(count, tuning.size()); ++i)
    midi_notes[i] = tuning[i];
  return tuning.size();
}

frethand_status frethand_synth_schedule_tab(frethand_synth* synth, const frethand_tab* tab) {
  constexpr const char* where = "frethand_synth_schedule_tab";
  if (!synth) return null_argument(where, "synth");
  if (!tab) return null_argument(where, "tab");
  return guarded(where, [&] {
    replace_score(*synth, tab->score);
    synth->dropped_notes = tab->dropped_notes;
    return FRETHAND_OK;
  });
}

size_t frethand_tab_dropped_note_count(const frethand_tab* tab) {
  return tab ? tab->dropped_notes : 0;
}

size_t frethand_synth_dropped_note_count(const frethand_synth* synth) {
  return synth ? synth->dropped_notes : 0;
}

frethand_status frethand_tab_evaluate(const frethand_tab* tab, const float* poses, size_t frames,
                                      double fps, double hand_length, frethand_evaluation* out) {
  constexpr const char* where = "frethand_tab_evaluate";
  if (const frethand_status s = check_take(where, tab, poses, frames, fps, hand_length)) return s;
  if (!out) return null_argument(where, "out");
  return guarded(where, [&] {
    Fretboard board;
    board.tuning = tab->score.tuning;
    // A value clamped onto a limit may round past it as a float: limits widened by that rounding.
    JointLimits limits = table2_limits();
    for (int i = 0; i < kPoseSize; ++i) {
      limits.lower[i] -= std::abs(limits.lower[i]) * FLT_EPSILON;
      limits.upper[i] += std::abs(limits.upper[i]) * FLT_EPSILON;
    }
    const EvaluationResult r =
        evaluate_poses(poses_from_floats(poses, frames), fps, tab->score, board,
                       HandSkeleton::from_hand_length(hand_length), limits);
    const NoteAccuracy& a = r.accuracy;
    *out = frethand_evaluation{a.precision(),       a.recall(),       a.f1(),
                               a.micro_precision(), a.micro_recall(), a.micro_f1(),
                               r.max_penetration,   r.wrist_jerk,     r.joint_limit_violations};
    return FRETHAND_OK;
  });
}

frethand_status frethand_tab_write_gltf(const frethand_tab* tab, const float* poses, size_t frames,
                                        double fps, double hand_length, int naming,
                                        const char* path) {
  constexpr const char* where = "frethand_tab_write_gltf";
  if (const frethand_status s = check_take(where, tab, poses, frames, fps, hand_length)) return s;
  if (!path) return null_argument(where, "path");
  if (naming < 0 || naming >= kSkeletonNamingCount)
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT, "%s: naming %d, allowed 0..%d", where, naming,
                kSkeletonNamingCount - 1);
#ifdef FRETHAND_C_HAS_IO
  return guarded(where, [&] {
    Fretboard board;
    board.tuning = tab->score.tuning;
    io::AnimationExportOptions options;
    options.naming = static_cast<SkeletonNaming>(naming);
    try {
      io::write_gltf(path, poses_from_floats(poses, frames), fps, tab->score, board,
                     HandSkeleton::from_hand_length(hand_length), options);
    } catch (const std::invalid_argument& e) { // a pose value that is not finite
      return fail(FRETHAND_ERROR_INVALID_ARGUMENT, "%s: %s", where, e.what());
    } catch (const std::runtime_error& e) { // a file that cannot be written
      return fail(FRETHAND_ERROR_IO, "%s: %s", where, e.what());
    }
    return FRETHAND_OK;
  });
#else
  return fail(FRETHAND_ERROR_UNSUPPORTED, "%s: built without the exporters", where);
#endif
}

size_t frethand_frame_count(double seconds, double fps) {
  if (!(std::isfinite(seconds) && seconds >= 0 && std::isfinite(fps) && fps > 0)) return 0;
  return frame_count(seconds, fps);
}

int frethand_joint_parent(int joint) {
  if (joint <= wrist || joint >= kJointCount) return -1;
  return kParent[joint];
}

namespace {
const char* side_joint_name(int joint, int naming, HandSide side) {
  if (joint < 0 || joint >= kJointCount || naming < 0 || naming >= kSkeletonNamingCount)
    return nullptr;
  return frethand::joint_name(joint, static_cast<SkeletonNaming>(naming), side);
}

frethand_status bone_offsets(const char* where, const void* handle, const HandSkeleton& hand,
                             HandSide side, float* offsets, size_t count) {
  if (!handle) return null_argument(where, side == HandSide::fretting ? "synth" : "picking");
  if (!offsets) return null_argument(where, "offsets");
  if (count < FRETHAND_BONE_OFFSET_FLOATS)
    return buffer_size(where, "offsets", count, FRETHAND_BONE_OFFSET_FLOATS);
  const std::array<Vec3, kJointCount> o = engine_bone_offsets(hand, side);
  for (int j = 0; j < kJointCount; ++j)
    for (int i = 0; i < 3; ++i) offsets[3 * j + i] = static_cast<float>(o[j][i]);
  return FRETHAND_OK;
}
} // namespace

const char* frethand_joint_name(int joint, int naming) {
  return side_joint_name(joint, naming, HandSide::fretting);
}

frethand_status frethand_synth_bone_offsets(const frethand_synth* synth, float* offsets,
                                            size_t count) {
  return bone_offsets("frethand_synth_bone_offsets", synth, synth ? synth->hand : HandSkeleton{},
                      HandSide::fretting, offsets, count);
}

frethand_status frethand_picking_create(const frethand_tab* tab, int32_t mode, double fps,
                                        double hand_length, frethand_picking** out) {
  constexpr const char* where = "frethand_picking_create";
  if (!tab) return null_argument(where, "tab");
  if (!out) return null_argument(where, "out");
  if (mode < FRETHAND_PICKING_PICK || mode > FRETHAND_PICKING_AUTO || !(fps >= 1 && fps <= 1000) ||
      !(hand_length >= 0.12 && hand_length <= 0.26))
    return fail(FRETHAND_ERROR_INVALID_ARGUMENT,
                "%s: mode %d (allowed 0..2), fps %g (1..1000), hand_length %g (0.12..0.26 m)",
                where, static_cast<int>(mode), fps, hand_length);
  return guarded(where, [&] {
    auto p = std::make_unique<frethand_picking>();
    p->board.tuning = tab->score.tuning;
    p->hand = HandSkeleton::from_hand_length(hand_length);
    PickingOptions po;
    po.mode = static_cast<PickingMode>(mode);
    po.fps = fps;
    p->picker.emplace(tab->score, p->board, p->hand, po);
    *out = p.release();
    return FRETHAND_OK;
  });
}

void frethand_picking_destroy(frethand_picking* picking) { delete picking; }

int32_t frethand_picking_mode_of(const frethand_picking* picking) {
  return picking ? static_cast<int32_t>(picking->picker->mode()) : -1;
}

size_t frethand_picking_frame_count(const frethand_picking* picking) {
  return picking ? picking->picker->frame_count() : 0;
}

frethand_status frethand_picking_frame(frethand_picking* picking, size_t frame, float* pose,
                                       size_t pose_count, float* rotations, size_t rotation_count,
                                       float* plectrum, size_t plectrum_count) {
  constexpr const char* where = "frethand_picking_frame";
  if (!picking) return null_argument(where, "picking");
  if (too_small(pose, pose_count, FRETHAND_POSE_SIZE))
    return buffer_size(where, "pose", pose_count, FRETHAND_POSE_SIZE);
  if (too_small(rotations, rotation_count, FRETHAND_ROTATION_FLOATS))
    return buffer_size(where, "rotations", rotation_count, FRETHAND_ROTATION_FLOATS);
  if (too_small(plectrum, plectrum_count, FRETHAND_PLECTRUM_FLOATS))
    return buffer_size(where, "plectrum", plectrum_count, FRETHAND_PLECTRUM_FLOATS);
  // PickingHand::frame neither allocates nor throws: no try block (see frethand_synth_step).
  Pose p;
  RightHandFrame seen;
  picking->picker->frame(frame, p, &seen);
  if (pose)
    for (int i = 0; i < kPoseSize; ++i) pose[i] = static_cast<float>(p[i]);
  if (rotations) {
    const HandFrames f = forward_kinematics(picking->hand, p);
    for (int j = 0; j < kJointCount; ++j)
      engine_quaternion(matrix_to_quat(f.local_rotation[j]), picking->last_rotation[j],
                        picking->has_last, rotations + 4 * j, false);
    picking->has_last = true;
  }
  if (plectrum) {
    std::fill(plectrum, plectrum + FRETHAND_PLECTRUM_FLOATS, 0.0f);
    plectrum[9] = 1.0f;
    if (seen.has_plectrum) {
      engine_point(seen.plectrum_grip, plectrum);
      engine_point(seen.plectrum_tip, plectrum + 3);
      const Quat q = matrix_to_quat(euler_to_matrix(euler_at(p, pose_index::wrist_rotation)));
      const float xyzw[4] = {static_cast<float>(q.x), static_cast<float>(q.y),
                             static_cast<float>(q.z), static_cast<float>(q.w)};
      std::copy(xyzw, xyzw + 4, plectrum + 6);
    }
  }
  return FRETHAND_OK;
}

const char* frethand_picking_joint_name(int joint, int naming) {
  return side_joint_name(joint, naming, HandSide::picking);
}

frethand_status frethand_picking_bone_offsets(const frethand_picking* picking, float* offsets,
                                              size_t count) {
  return bone_offsets("frethand_picking_bone_offsets", picking,
                      picking ? picking->hand : HandSkeleton{}, HandSide::picking, offsets, count);
}

} // extern "C"
