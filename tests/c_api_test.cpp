// The C ABI (c_api.h) against the C++ API it wraps: the C example (a C99 program linked with
// libfrethand_c.a) plays tabs bit-identically to Synthesizer; the shared library works through
// dlopen; misuse gets status codes; the frame path does not allocate. Bit-identical is what
// c_api.h promises a C++ caller built with the same compiler and flags as the library, and this
// executable is one: the build compiles it and the C library alike, with the frethand target's
// floating-point options (cmake/FrethandFloatingPoint.cmake), so no comparison of frames here has
// a tolerance.
// Cases that read the shared corpus are the doctest suite "corpus" (corpus.hpp).
#include <frethand/c_api.h>
#include <frethand/core/engine_skeleton.hpp>
#include <frethand/eval/metrics.hpp>
#include <frethand/io/reader.hpp>
#include <frethand/perform/initial_pose.hpp>
#include <frethand/perform/picking.hpp>
#include <frethand/perform/procedural.hpp>
#include <frethand/perform/synthesizer.hpp>
#include <frethand/plan/played_order.hpp>

#include "nn_fixture.hpp"

#include <dlfcn.h>
#include <doctest/doctest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <new>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace frethand;

#include "corpus.hpp"
// Allocation counting for the whole test executable (libfrethand_c.a is linked in).
#include "counting_new.hpp"

namespace {

const std::string kModel = FRETHAND_SOURCE_DIR "/bench/models/reference_baseline.fhm";
const std::string kNotesOnly = FRETHAND_SOURCE_DIR "/bench/models/reference_notes_only.fhm";
constexpr double kTail = 0.5; // the example and `frethand play` render 0.5 s past the last note

std::vector<unsigned char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in, "cannot read " << path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The C++ API, exactly as src/cli/performance.cpp plays a tab.
std::vector<SynthFrame> cpp_performance(const std::string& tab, const std::string& model_path,
                                        bool ik = true) {
  const Score score = played_order(io::read_score(tab)); // as frethand_synth_load_tab reads it
  Fretboard board;
  board.tuning = score.tuning;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  nn::Result<Model> model = Model::load(model_path);
  REQUIRE(model);
  SynthesizerOptions so;
  so.ik = ik;
  so.note_capacity = score.notes.size() + 1;
  Synthesizer synth(model.value(), board, hand, so);
  CHECK(synth.schedule(score) == 0);
  synth.start(initial_pose(score, board, hand));
  const std::size_t frames = frame_count(score.end_time() + kTail, so.fps);
  std::vector<SynthFrame> out;
  for (std::size_t k = 0; k < frames; ++k) out.push_back(synth.step());
  return out;
}

// The rows of the C example's CSV (header dropped), every field as a float.
std::vector<std::vector<float>> run_c_example(const std::string& args,
                                              const std::string& env = "") {
  const std::string command = env + " " + FRETHAND_C_EXAMPLE + " " + args;
  std::FILE* p = popen(command.c_str(), "r");
  REQUIRE(p);
  std::string text;
  char buf[1 << 16];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  REQUIRE_MESSAGE(pclose(p) == 0, command);
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  CHECK(line.rfind("frame,time,pose_0,", 0) == 0);
  std::vector<std::vector<float>> rows;
  while (std::getline(in, line)) {
    std::vector<float> row;
    for (const char* c = line.c_str(); *c; ++c) {
      char* end = nullptr;
      row.push_back(std::strtof(c, &end)); // %.9g round-trips a float exactly
      c = end;
      if (!*c) break;
    }
    rows.push_back(row);
  }
  return rows;
}

constexpr std::size_t kRowSize =
    2 + FRETHAND_POSE_SIZE + FRETHAND_ROTATION_FLOATS + FRETHAND_FINGERTIP_FLOATS;

// Engine-frame joint rotations computed independently of the ABI's quaternion shortcut: FK
// matrices of the pose, reflected by the exporters' mirror_to_engine, then glm's quat_cast.
void check_engine_rotations(const HandSkeleton& hand, const Pose& pose, const float* xyzw) {
  const HandFrames f = forward_kinematics(hand, pose);
  for (int j = 0; j < kJointCount; ++j) {
    const Quat q = glm::quat_cast(mirror_to_engine(f.local_rotation[j]));
    const double dot =
        q.x * xyzw[4 * j] + q.y * xyzw[4 * j + 1] + q.z * xyzw[4 * j + 2] + q.w * xyzw[4 * j + 3];
    CHECK(std::abs(dot) == doctest::Approx(1.0).epsilon(1e-6)); // q and -q are one rotation
  }
}

void check_frame(const SynthFrame& cpp, const float* pose, const float* rotations,
                 const float* tips, const HandSkeleton& hand) {
  for (int i = 0; i < kPoseSize; ++i) REQUIRE(pose[i] == static_cast<float>(cpp.pose[i]));
  check_engine_rotations(hand, cpp.pose, rotations);
  const HandFrames f = forward_kinematics(hand, cpp.pose);
  for (int k = 0; k < kFingerCount; ++k) {
    const Vec3 tip = f.position[fingertip_joint(k + 1)];
    CHECK(tips[3 * k] == static_cast<float>(tip.x));
    CHECK(tips[3 * k + 1] == static_cast<float>(tip.y));
    CHECK(tips[3 * k + 2] == static_cast<float>(-tip.z)); // M = diag(1, 1, -1)
  }
}

struct Handles {
  frethand_model* model = nullptr;
  frethand_synth* synth = nullptr;
  explicit Handles(const std::string& model_path = kModel,
                   const frethand_synth_options* o = nullptr) {
    REQUIRE(frethand_model_load_file(model_path.c_str(), &model) == FRETHAND_OK);
    REQUIRE(frethand_synth_create(model, o, &synth) == FRETHAND_OK);
  }
  ~Handles() {
    frethand_synth_destroy(synth);
    frethand_model_destroy(model);
  }
  Handles(const Handles&) = delete;
  Handles& operator=(const Handles&) = delete;
};

frethand_status step(frethand_synth* s, float* pose, float* rot, float* tips) {
  return frethand_synth_step(s, pose, FRETHAND_POSE_SIZE, rot, FRETHAND_ROTATION_FLOATS, tips,
                             FRETHAND_FINGERTIP_FLOATS, nullptr);
}

// The C example's CSV of a tab against the C++ API's frames (sizes kept small for ASan CI).
void check_c_example(const std::string& tab, bool ik) {
  CAPTURE(tab);
  CAPTURE(ik);
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const std::vector<SynthFrame> cpp = cpp_performance(tab, kModel, ik);
  const auto rows =
      run_c_example("--model '" + kModel + "' " + (ik ? "" : "--no-ik ") + "'" + tab + "'");
  REQUIRE(rows.size() == cpp.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    CAPTURE(k);
    REQUIRE(rows[k].size() == kRowSize);
    CHECK(rows[k][0] == static_cast<float>(k));
    CHECK(rows[k][1] == doctest::Approx(cpp[k].time).epsilon(1e-6));
    const float* pose = rows[k].data() + 2;
    const float* rot = pose + FRETHAND_POSE_SIZE;
    check_frame(cpp[k], pose, rot, rot + FRETHAND_ROTATION_FLOATS, hand);
    // Signs kept continuous: each joint's quaternion on the previous frame's side.
    for (int j = 0; k > 0 && j < kJointCount; ++j) {
      const float* before = rows[k - 1].data() + 2 + FRETHAND_POSE_SIZE + 4 * j;
      float dot = 0;
      for (int i = 0; i < 4; ++i) dot += before[i] * rot[4 * j + i];
      CHECK(dot >= 0);
    }
  }
}

} // namespace

TEST_CASE("the C example, linked statically, plays tabs bit-identically to the C++ API") {
  // A 7-string ASCII tab, IK on and off.
  for (bool ik : {true, false})
    check_c_example(FRETHAND_FIXTURE_DIR "/io/ascii/seven_string.txt", ik);
}

TEST_CASE("the C example plays corpus tabs bit-identically to the C++ API" *
          doctest::test_suite("corpus")) {
  // GP3 hammer-ons, GP5 chords.
  for (const char* tab : {"guitarpro/gp3/hammer.gp3", "guitarpro/gp5/chords.gp5"})
    check_c_example(test::corpus_file(tab), true);
}

TEST_CASE("the C example's default model is the shipped Baseline") {
  const std::string shipped = FRETHAND_SOURCE_DIR "/weights_tool/models/baseline.fhm";
  const std::string tab = FRETHAND_FIXTURE_DIR "/io/ascii/labels_drop_d.tab";
  const std::vector<SynthFrame> cpp = cpp_performance(tab, shipped);
  const auto rows = run_c_example("'" + tab + "'", "env -u FRETHAND_MODEL");
  REQUIRE(rows.size() == cpp.size());
  for (std::size_t k = 0; k < rows.size(); ++k)
    for (int i = 0; i < kPoseSize; ++i)
      REQUIRE(rows[k][2 + i] == static_cast<float>(cpp[k].pose[i]));
}

TEST_CASE("the C example takes its model from FRETHAND_MODEL and reports a missing one") {
  const std::string tab = FRETHAND_FIXTURE_DIR "/io/ascii/labels_drop_d.tab";
  const auto rows = run_c_example("'" + tab + "'", "FRETHAND_MODEL='" + kNotesOnly + "'");
  const double end = io::read_score(tab).end_time();
  CHECK(rows.size() == frame_count(end + kTail, 60));
  CHECK(frethand_frame_count(end + kTail, 60) == rows.size());
  const std::string missing =
      std::string("FRETHAND_MODEL=/nonexistent.fhm ") + FRETHAND_C_EXAMPLE + " '" + tab + "' 2>&1";
  std::FILE* p = popen(missing.c_str(), "r");
  REQUIRE(p);
  char buf[512] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, p);
  CHECK(pclose(p) != 0);
  CHECK(std::string(buf, n).find("FRETHAND_ERROR_IO") != std::string::npos);
}

TEST_CASE("notes scheduled one by one, before start or live, play as the C++ API plays them") {
  const std::string tab = FRETHAND_FIXTURE_DIR "/io/ascii/labels_drop_d.tab"; // drop D: a tuning
  const Score score = io::read_score(tab);
  const std::vector<SynthFrame> cpp = cpp_performance(tab, kModel);
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  Handles h;
  const std::vector<int32_t> tuning(score.tuning.begin(), score.tuning.end());
  REQUIRE(frethand_synth_set_tuning(h.synth, tuning.data(), tuning.size()) == FRETHAND_OK);
  // Dead and tapped notes are no fretting goal in C++; the C ABI has no techniques.
  for (const Note& n : score.notes)
    if (n.is_fretting_goal())
      REQUIRE(frethand_synth_schedule_note(h.synth, n.string, n.fret, n.onset, n.duration) ==
              FRETHAND_OK);
  REQUIRE(frethand_synth_start(h.synth) == FRETHAND_OK);
  float pose[FRETHAND_POSE_SIZE], rot[FRETHAND_ROTATION_FLOATS], tips[FRETHAND_FINGERTIP_FLOATS];
  for (const SynthFrame& f : cpp) {
    REQUIRE(step(h.synth, pose, rot, tips) == FRETHAND_OK);
    check_frame(f, pose, rot, tips, hand);
  }

  // Live: start from the same first pose with nothing scheduled, then schedule while running.
  std::vector<float> first(kPoseSize);
  Fretboard board;
  board.tuning = score.tuning;
  const Pose initial = initial_pose(score, board, hand);
  for (int i = 0; i < kPoseSize; ++i) first[i] = static_cast<float>(initial[i]);
  nn::Result<Model> model = Model::load(kModel);
  REQUIRE(model);
  Synthesizer synth(model.value(), board, hand);
  Pose from_float;
  for (int i = 0; i < kPoseSize; ++i) from_float[i] = first[i];
  synth.start(from_float);
  REQUIRE(frethand_synth_start_from_pose(h.synth, first.data(), first.size()) == FRETHAND_OK);
  for (const Note& n : score.notes) {
    synth.schedule(n);
    if (n.is_fretting_goal())
      REQUIRE(frethand_synth_schedule_note(h.synth, n.string, n.fret, n.onset, n.duration) ==
              FRETHAND_OK);
  }
  for (std::size_t k = 0; k < cpp.size(); ++k) {
    REQUIRE(step(h.synth, pose, rot, tips) == FRETHAND_OK);
    check_frame(synth.step(), pose, rot, tips, hand);
  }
}

TEST_CASE("pitch-only live notes play as the C++ API's Synthesizer::schedule(note) plays them") {
  const std::string tab = FRETHAND_FIXTURE_DIR "/io/ascii/labels_drop_d.tab"; // drop D: a tuning
  const Score score = io::read_score(tab);
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  Handles h;
  const std::vector<int32_t> tuning(score.tuning.begin(), score.tuning.end());
  REQUIRE(frethand_synth_set_tuning(h.synth, tuning.data(), tuning.size()) == FRETHAND_OK);
  CHECK(frethand_synth_schedule_pitch(h.synth, 60, 0, 1) == FRETHAND_ERROR_STATE); // not running
  Fretboard board;
  board.tuning = score.tuning;
  const Pose initial = initial_pose(score, board, hand);
  std::vector<float> first(kPoseSize);
  Pose from_float;
  for (int i = 0; i < kPoseSize; ++i)
    first[i] = static_cast<float>(initial[i]), from_float[i] = first[i];
  nn::Result<Model> model = Model::load(kModel);
  REQUIRE(model);
  Synthesizer synth(model.value(), board, hand);
  synth.start(from_float);
  REQUIRE(frethand_synth_start_from_pose(h.synth, first.data(), first.size()) == FRETHAND_OK);
  CHECK(frethand_synth_schedule_pitch(h.synth, 128, 0, 1) == FRETHAND_ERROR_INVALID_ARGUMENT);
  CHECK(frethand_synth_schedule_pitch(h.synth, 60, 0, 0) == FRETHAND_ERROR_INVALID_ARGUMENT);
  std::size_t scheduled = 0;
  for (const Note& n : score.notes) {
    if (n.pitch < 0 || has(n.techniques, Technique::dead_note)) continue;
    Note pitch_only;
    pitch_only.string = 0;
    pitch_only.pitch = n.pitch;
    pitch_only.onset = n.onset;
    pitch_only.duration = n.duration;
    synth.schedule(pitch_only);
    REQUIRE(frethand_synth_schedule_pitch(h.synth, n.pitch, n.onset, n.duration) == FRETHAND_OK);
    ++scheduled;
  }
  CHECK(scheduled > 4);
  float pose[FRETHAND_POSE_SIZE], rot[FRETHAND_ROTATION_FLOATS], tips[FRETHAND_FINGERTIP_FLOATS];
  std::size_t pressing = 0;
  for (std::size_t k = 0; k < frame_count(score.end_time() + kTail, 60); ++k) {
    REQUIRE(step(h.synth, pose, rot, tips) == FRETHAND_OK);
    const SynthFrame& f = synth.step();
    pressing += !f.goals.empty();
    check_frame(f, pose, rot, tips, hand);
  }
  CHECK(pressing > 0);
}

TEST_CASE("the shared library loads with dlopen and plays like the C++ API") {
  void* lib = dlopen(FRETHAND_C_SHARED_LIB, RTLD_NOW | RTLD_LOCAL);
  REQUIRE_MESSAGE(lib, dlerror());
  const auto symbol = [&](const char* name) {
    void* p = dlsym(lib, name);
    REQUIRE_MESSAGE(p, name);
    return p;
  };
  using Version = const char* (*)();
  using LoadMemory = frethand_status (*)(const void*, size_t, frethand_model**);
  using Create =
      frethand_status (*)(const frethand_model*, const frethand_synth_options*, frethand_synth**);
  using LoadTab = frethand_status (*)(frethand_synth*, const char*, double, int32_t, double*);
  using Start = frethand_status (*)(frethand_synth*);
  using Step = decltype(&frethand_synth_step);
  using DestroySynth = void (*)(frethand_synth*);
  using DestroyModel = void (*)(frethand_model*);
  using LastError = const char* (*)();
  const auto version = reinterpret_cast<Version>(symbol("frethand_version"));
  const auto load = reinterpret_cast<LoadMemory>(symbol("frethand_model_load_memory"));
  const auto create = reinterpret_cast<Create>(symbol("frethand_synth_create"));
  const auto load_tab = reinterpret_cast<LoadTab>(symbol("frethand_synth_load_tab"));
  const auto start = reinterpret_cast<Start>(symbol("frethand_synth_start"));
  const auto step_fn = reinterpret_cast<Step>(symbol("frethand_synth_step"));
  const auto destroy_synth = reinterpret_cast<DestroySynth>(symbol("frethand_synth_destroy"));
  const auto destroy_model = reinterpret_cast<DestroyModel>(symbol("frethand_model_destroy"));
  const auto last_error = reinterpret_cast<LastError>(symbol("frethand_last_error"));
  CHECK(std::string(version()) == frethand_version());
  // Only the C functions are exported, not the C++ inside.
  CHECK(dlsym(lib, "_ZN8frethand2io10read_scoreERKNSt7__cxx1112basic_stringIcSt11char_"
                   "traitsIcESaIcEEERKNS0_11ReadOptionsE") == nullptr);

  const std::vector<unsigned char> bytes = bytes_of(kModel);
  frethand_model* model = nullptr;
  REQUIRE(load(bytes.data(), bytes.size(), &model) == FRETHAND_OK);
  frethand_synth* synth = nullptr;
  REQUIRE(create(model, nullptr, &synth) == FRETHAND_OK);
  destroy_model(model); // the synthesizer keeps it
  const std::string tab = FRETHAND_FIXTURE_DIR "/io/ascii/labels_drop_d.tab";
  double end = 0;
  REQUIRE(load_tab(synth, tab.c_str(), 0, -1, &end) == FRETHAND_OK);
  CHECK(end == io::read_score(tab).end_time());
  CHECK(step_fn(synth, nullptr, 0, nullptr, 0, nullptr, 0, nullptr) == FRETHAND_ERROR_STATE);
  CHECK(std::string(last_error()).find("not started") != std::string::npos);
  REQUIRE(start(synth) == FRETHAND_OK);
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  float pose[FRETHAND_POSE_SIZE], rot[FRETHAND_ROTATION_FLOATS], tips[FRETHAND_FINGERTIP_FLOATS];
  double time = -1;
  for (const SynthFrame& f : cpp_performance(tab, kModel)) {
    REQUIRE(step_fn(synth, pose, FRETHAND_POSE_SIZE, rot, FRETHAND_ROTATION_FLOATS, tips,
                    FRETHAND_FINGERTIP_FLOATS, &time) == FRETHAND_OK);
    CHECK(time == f.time);
    check_frame(f, pose, rot, tips, hand);
  }
  destroy_synth(synth);
  CHECK(dlclose(lib) == 0);
}

TEST_CASE("misuse gets a status and a message, never a crash") {
  frethand_model* model = nullptr;
  frethand_synth* synth = nullptr;
  float pose[FRETHAND_POSE_SIZE] = {}, rot[FRETHAND_ROTATION_FLOATS] = {},
        tips[FRETHAND_FINGERTIP_FLOATS] = {}, offsets[FRETHAND_BONE_OFFSET_FLOATS] = {};
  const auto says = [](const char* text) {
    return std::strstr(frethand_last_error(), text) != nullptr;
  };

  SUBCASE("null handles and outputs") {
    CHECK(frethand_model_load_file(nullptr, &model) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(says("frethand_model_load_file: path is NULL"));
    CHECK(frethand_model_load_file(kModel.c_str(), nullptr) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_model_load_memory(nullptr, 10, &model) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_model_load_memory(pose, sizeof pose, nullptr) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_synth_create(nullptr, nullptr, &synth) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_synth_set_tuning(nullptr, nullptr, 6) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_synth_schedule_note(nullptr, 1, 1, 0, 1) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_synth_load_tab(nullptr, "x", 0, -1, nullptr) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_synth_start(nullptr) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_synth_start_from_pose(nullptr, pose, 31) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(step(nullptr, pose, rot, tips) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(says("frethand_synth_step: synth is NULL"));
    CHECK(frethand_synth_bone_offsets(nullptr, offsets, 63) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(model == nullptr);
    CHECK(synth == nullptr);
    frethand_model_destroy(nullptr);
    frethand_synth_destroy(nullptr);
    frethand_synth_options_default(nullptr);
    Handles h;
    CHECK(frethand_synth_load_tab(h.synth, nullptr, 0, -1, nullptr) ==
          FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_synth_start_from_pose(h.synth, nullptr, 31) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_synth_set_tuning(h.synth, nullptr, 6) == FRETHAND_ERROR_NULL_ARGUMENT);
    CHECK(frethand_synth_bone_offsets(h.synth, nullptr, 63) == FRETHAND_ERROR_NULL_ARGUMENT);
  }

  SUBCASE("wrong sizes and states") {
    Handles h;
    CHECK(step(h.synth, pose, rot, tips) == FRETHAND_ERROR_STATE);
    REQUIRE(frethand_synth_start(h.synth) == FRETHAND_OK); // no notes: the rest pose
    CHECK(frethand_synth_step(h.synth, pose, 30, nullptr, 0, nullptr, 0, nullptr) ==
          FRETHAND_ERROR_BUFFER_SIZE);
    CHECK(says("pose holds 30 floats, needs 31"));
    CHECK(frethand_synth_step(h.synth, nullptr, 0, rot, 83, nullptr, 0, nullptr) ==
          FRETHAND_ERROR_BUFFER_SIZE);
    CHECK(frethand_synth_step(h.synth, nullptr, 0, nullptr, 0, tips, 11, nullptr) ==
          FRETHAND_ERROR_BUFFER_SIZE);
    double time = -1;
    CHECK(frethand_synth_step(h.synth, nullptr, 0, nullptr, 0, nullptr, 0, &time) == FRETHAND_OK);
    CHECK(time == 0); // the failed calls did not advance
    CHECK(frethand_synth_start_from_pose(h.synth, pose, 30) == FRETHAND_ERROR_BUFFER_SIZE);
    CHECK(frethand_synth_bone_offsets(h.synth, offsets, 62) == FRETHAND_ERROR_BUFFER_SIZE);
    // A NaN pose is clamped to the rest values, never propagated.
    pose[7] = std::nanf("");
    REQUIRE(frethand_synth_start_from_pose(h.synth, pose, 31) == FRETHAND_OK);
    REQUIRE(step(h.synth, pose, rot, tips) == FRETHAND_OK);
    for (float v : pose) CHECK(std::isfinite(v));
  }

  SUBCASE("values out of range") {
    frethand_synth_options o;
    frethand_synth_options_default(&o);
    Handles h(kModel, &o);
    for (auto bad : {&frethand_synth_options::fps, &frethand_synth_options::hand_length}) {
      for (double v : {0.0, -1.0, 1e9, std::nan("")}) {
        frethand_synth_options b = o;
        b.*bad = v;
        CHECK(frethand_synth_create(h.model, &b, &synth) == FRETHAND_ERROR_INVALID_ARGUMENT);
      }
    }
    frethand_synth_options b = o;
    b.note_capacity = 0;
    CHECK(frethand_synth_create(h.model, &b, &synth) == FRETHAND_ERROR_INVALID_ARGUMENT);
    CHECK(synth == nullptr);
    CHECK(frethand_synth_schedule_note(h.synth, 0, 1, 0, 1) == FRETHAND_ERROR_INVALID_ARGUMENT);
    CHECK(frethand_synth_schedule_note(h.synth, 7, 1, 0, 1) == FRETHAND_ERROR_INVALID_ARGUMENT);
    CHECK(says("string 7, this guitar has 1..6"));
    CHECK(frethand_synth_schedule_note(h.synth, 1, -1, 0, 1) == FRETHAND_ERROR_INVALID_ARGUMENT);
    CHECK(frethand_synth_schedule_note(h.synth, 1, 25, 0, 1) == FRETHAND_ERROR_INVALID_ARGUMENT);
    for (double d : {0.0, -1.0, HUGE_VAL, std::nan("")})
      CHECK(frethand_synth_schedule_note(h.synth, 1, 1, 0, d) == FRETHAND_ERROR_INVALID_ARGUMENT);
    CHECK(frethand_synth_schedule_note(h.synth, 1, 1, std::nan(""), 1) ==
          FRETHAND_ERROR_INVALID_ARGUMENT);
    const int32_t seven[] = {64, 59, 55, 50, 45, 40, 35}, loud[] = {128};
    CHECK(frethand_synth_set_tuning(h.synth, seven, 0) == FRETHAND_ERROR_INVALID_ARGUMENT);
    CHECK(frethand_synth_set_tuning(h.synth, seven, 9) == FRETHAND_ERROR_INVALID_ARGUMENT);
    CHECK(frethand_synth_set_tuning(h.synth, loud, 1) == FRETHAND_ERROR_INVALID_ARGUMENT);
    REQUIRE(frethand_synth_set_tuning(h.synth, seven, 7) == FRETHAND_OK);
    CHECK(frethand_synth_schedule_note(h.synth, 7, 3, 0, 1) == FRETHAND_OK);
    CHECK(frethand_synth_load_tab(h.synth, "x.gp5", -5, -1, nullptr) ==
          FRETHAND_ERROR_INVALID_ARGUMENT);
    CHECK(frethand_joint_parent(-1) == -1);
    CHECK(frethand_joint_parent(FRETHAND_JOINT_COUNT) == -1);
    CHECK(frethand_joint_name(FRETHAND_JOINT_COUNT, FRETHAND_NAMING_UNITY) == nullptr);
    CHECK(frethand_joint_name(0, 4) == nullptr);
    CHECK(frethand_joint_name(0, -1) == nullptr);
    CHECK(std::string(frethand_status_name(99)) == "unknown status");
  }

  SUBCASE("the note buffer is full") {
    frethand_synth_options o;
    frethand_synth_options_default(&o);
    o.note_capacity = 2;
    Handles h(kModel, &o);
    REQUIRE(frethand_synth_start(h.synth) == FRETHAND_OK);
    CHECK(frethand_synth_schedule_note(h.synth, 1, 1, 1, 1) == FRETHAND_OK);
    CHECK(frethand_synth_schedule_note(h.synth, 2, 1, 1, 1) == FRETHAND_OK);
    CHECK(frethand_synth_schedule_note(h.synth, 3, 1, 1, 1) == FRETHAND_ERROR_CAPACITY);
    CHECK(step(h.synth, pose, rot, tips) == FRETHAND_OK);
  }

  SUBCASE("bad model bytes, truncated and corrupted model files") {
    const std::vector<unsigned char> good = bytes_of(kModel);
    CHECK(frethand_model_load_memory(nullptr, 0, &model) == FRETHAND_ERROR_BAD_MODEL);
    const char garbage[] = "definitely not a frethand model file";
    CHECK(frethand_model_load_memory(garbage, sizeof garbage, &model) == FRETHAND_ERROR_BAD_MODEL);
    CHECK(says("model bytes: "));
    // Every prefix of the header region, then prefixes across the tensors.
    std::vector<std::size_t> cuts;
    for (std::size_t n = 0; n < 2048; ++n) cuts.push_back(n);
    for (std::size_t n = 2048; n < good.size(); n += good.size() / 97) cuts.push_back(n);
    cuts.push_back(good.size() - 1);
    for (std::size_t n : cuts) {
      CAPTURE(n);
      REQUIRE(frethand_model_load_memory(good.data(), n, &model) == FRETHAND_ERROR_BAD_MODEL);
    }
    // Single flipped bytes: an error or (a flip the format cannot see) a usable model.
    for (std::size_t at = 0; at < good.size(); at += good.size() / 211 + 1) {
      std::vector<unsigned char> bad = good;
      bad[at] ^= 0x5a;
      CAPTURE(at);
      model = nullptr;
      const frethand_status s = frethand_model_load_memory(bad.data(), bad.size(), &model);
      REQUIRE((s == FRETHAND_OK || s == FRETHAND_ERROR_BAD_MODEL));
      CHECK((s == FRETHAND_OK) == (model != nullptr)); // never written on failure
      frethand_model_destroy(model);
    }
    model = nullptr;
    CHECK(frethand_model_load_file("/nonexistent/model.fhm", &model) == FRETHAND_ERROR_IO);
    CHECK(says("/nonexistent/model.fhm"));
    const std::string tab = FRETHAND_FIXTURE_DIR "/io/ascii/labels_drop_d.tab";
    CHECK(frethand_model_load_file(tab.c_str(), &model) == FRETHAND_ERROR_BAD_MODEL);
    CHECK(model == nullptr);
  }

  SUBCASE("missing and foreign tab files") {
    Handles h;
    CHECK(frethand_synth_load_tab(h.synth, "/nonexistent.gp5", 0, -1, nullptr) ==
          FRETHAND_ERROR_IO);
    CHECK(frethand_synth_load_tab(h.synth, kModel.c_str(), 0, -1, nullptr) ==
          FRETHAND_ERROR_BAD_TAB);
    CHECK(says(kModel.c_str()));
  }
}

TEST_CASE("truncated corpus tab files get a status, never a crash" *
          doctest::test_suite("corpus")) {
  float pose[FRETHAND_POSE_SIZE] = {}, rot[FRETHAND_ROTATION_FLOATS] = {},
        tips[FRETHAND_FINGERTIP_FLOATS] = {};
  Handles h;
  const std::string path = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") +
                           "/frethand_c_api_truncated_" + std::to_string(::getpid());
  for (const char* name :
       {"guitarpro/gp5/chords.gp5", "musicxml/71e-TabStaves.xml", "guitarpro/gp/hammer.gp"}) {
    const std::string tab = test::corpus_file(name);
    const std::vector<unsigned char> whole = bytes_of(tab);
    for (std::size_t n = 0; n < whole.size(); n += whole.size() / 40 + 1) {
      CAPTURE(tab);
      CAPTURE(n);
      {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(whole.data()), static_cast<std::streamsize>(n));
      }
      const frethand_status s = frethand_synth_load_tab(h.synth, path.c_str(), 0, -1, nullptr);
      REQUIRE((s == FRETHAND_OK || s == FRETHAND_ERROR_BAD_TAB));
      if (s == FRETHAND_OK) {
        REQUIRE(frethand_synth_start(h.synth) == FRETHAND_OK);
        CHECK(step(h.synth, pose, rot, tips) == FRETHAND_OK);
      } else {
        CHECK(step(h.synth, pose, rot, tips) == FRETHAND_ERROR_STATE);
      }
    }
  }
  std::remove(path.c_str());
}

TEST_CASE("frethand_synth_load_tab passes tempo and track to the readers") {
  Handles h;
  const std::string tab = FRETHAND_FIXTURE_DIR "/io/ascii/labels_drop_d.tab"; // no tempo: 120
  const double end = io::read_score(tab).end_time();
  double at_120 = -1, at_60 = -1;
  REQUIRE(frethand_synth_load_tab(h.synth, tab.c_str(), 0, -1, &at_120) == FRETHAND_OK);
  REQUIRE(frethand_synth_load_tab(h.synth, tab.c_str(), 60, 0, &at_60) == FRETHAND_OK);
  CHECK(at_120 == end);
  CHECK(at_60 == doctest::Approx(2 * end));
  CHECK(frethand_synth_load_tab(h.synth, tab.c_str(), 0, 1, nullptr) == FRETHAND_ERROR_BAD_TAB);
  CHECK(std::strstr(frethand_last_error(), "does not exist") != nullptr);
}

TEST_CASE(
    "frethand_synth_load_tab plays the repeats; FRETHAND_LOAD_AS_WRITTEN keeps the written order") {
  Handles h;
  const std::string tab = FRETHAND_FIXTURE_DIR "/io/played/repeats.atex";
  const Score written = io::read_score(tab);
  double played = -1, as_written = -1, same = -1;
  REQUIRE(frethand_synth_load_tab(h.synth, tab.c_str(), 0, -1, &played) == FRETHAND_OK);
  REQUIRE(frethand_synth_load_tab_with(h.synth, tab.c_str(), 0, -1, FRETHAND_LOAD_AS_WRITTEN,
                                       &as_written) == FRETHAND_OK);
  REQUIRE(frethand_synth_load_tab_with(h.synth, tab.c_str(), 0, -1, 0, &same) == FRETHAND_OK);
  CHECK(as_written == written.end_time());
  CHECK(played == doctest::Approx(played_order(written).end_time()));
  CHECK(played > 2 * as_written); // 23 bars played of 9 written
  CHECK(same == played);
  CHECK(frethand_synth_load_tab_with(h.synth, tab.c_str(), 0, -1, 6, nullptr) ==
        FRETHAND_ERROR_INVALID_ARGUMENT);
  CHECK(std::strstr(frethand_last_error(), "flags") != nullptr);
  CHECK(frethand_synth_load_tab_with(nullptr, tab.c_str(), 0, -1, 0, nullptr) ==
        FRETHAND_ERROR_NULL_ARGUMENT);
}

TEST_CASE("frethand_last_error is per thread") {
  CHECK(frethand_synth_start(nullptr) == FRETHAND_ERROR_NULL_ARGUMENT);
  const std::string mine = frethand_last_error();
  std::string theirs_before, theirs_after;
  std::thread([&] {
    theirs_before = frethand_last_error();
    frethand_synth_step(nullptr, nullptr, 0, nullptr, 0, nullptr, 0, nullptr);
    theirs_after = frethand_last_error();
  }).join();
  CHECK(theirs_before.empty());
  CHECK(theirs_after.find("frethand_synth_step") != std::string::npos);
  CHECK(std::string(frethand_last_error()) == mine);
}

TEST_CASE("one model, one synthesizer per thread: the same frames as one thread alone" *
          doctest::test_suite("corpus")) {
  const std::string tab = test::corpus_file("guitarpro/gp3/hammer.gp3");
  frethand_model* model = nullptr;
  REQUIRE(frethand_model_load_file(kNotesOnly.c_str(), &model) == FRETHAND_OK);
  constexpr int kFrames = 120, kThreads = 3;
  std::vector<std::vector<float>> poses(kThreads + 1);
  std::vector<frethand_status> status(kThreads + 1, FRETHAND_OK);
  const auto play = [&](int i) {
    frethand_synth* s = nullptr;
    frethand_status st = frethand_synth_create(model, nullptr, &s);
    if (st == FRETHAND_OK) st = frethand_synth_load_tab(s, tab.c_str(), 0, -1, nullptr);
    if (st == FRETHAND_OK) st = frethand_synth_start(s);
    float pose[FRETHAND_POSE_SIZE];
    for (int k = 0; st == FRETHAND_OK && k < kFrames; ++k) {
      st = frethand_synth_step(s, pose, FRETHAND_POSE_SIZE, nullptr, 0, nullptr, 0, nullptr);
      poses[i].insert(poses[i].end(), pose, pose + FRETHAND_POSE_SIZE);
    }
    frethand_synth_destroy(s);
    status[i] = st;
  };
  play(kThreads);
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) threads.emplace_back(play, i);
  for (std::thread& t : threads) t.join();
  frethand_model_destroy(model);
  for (int i = 0; i <= kThreads; ++i) {
    CHECK(status[i] == FRETHAND_OK);
    CHECK(poses[i] == poses[kThreads]);
  }
}

TEST_CASE("stepping and live scheduling do not allocate" * doctest::test_suite("corpus")) {
  Handles h;
  const std::string tab = test::corpus_file("guitarpro/gp5/chords.gp5");
  REQUIRE(frethand_synth_load_tab(h.synth, tab.c_str(), 0, -1, nullptr) == FRETHAND_OK);
  REQUIRE(frethand_synth_start(h.synth) == FRETHAND_OK);
  float pose[FRETHAND_POSE_SIZE], rot[FRETHAND_ROTATION_FLOATS], tips[FRETHAND_FINGERTIP_FLOATS];
  double time = 0;
  const long before = counting_new::allocations.load();
  for (int k = 0; k < 300; ++k) {
    if (k % 10 == 0)
      frethand_synth_schedule_note(h.synth, 1 + k % 6, 1 + k % 12, 0.2 + k / 60.0, 0.3);
    frethand_synth_step(h.synth, pose, FRETHAND_POSE_SIZE, rot, FRETHAND_ROTATION_FLOATS, tips,
                        FRETHAND_FINGERTIP_FLOATS, &time);
    frethand_synth_step(h.synth, pose, 1, nullptr, 0, nullptr, 0, nullptr); // fails, no text alloc
  }
  const long during = counting_new::allocations.load() - before;
  CHECK(during == 0);
  CHECK(time == doctest::Approx(299 / 60.0));
  // The counter does see allocations (a start builds a new hand).
  REQUIRE(frethand_synth_start(h.synth) == FRETHAND_OK);
  CHECK(counting_new::allocations.load() - before > 0);
}

TEST_CASE("a network whose output is not finite: the Synthesizer and the C ABI report it") {
  const std::vector<unsigned char> broken = nn_test::with_overflowing_output(bytes_of(kModel));
  nn::Result<Model> loaded = Model::load(broken.data(), broken.size());
  REQUIRE(loaded); // every weight is finite: only the forward pass overflows
  Note n;
  n.string = 2, n.fret = 5, n.onset = 0.1, n.duration = 0.5;

  // C++: every frame says so, and the hand holds its previous pose.
  const Fretboard board;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  Synthesizer synth(loaded.value(), board, hand);
  REQUIRE(synth.schedule(n));
  synth.start(rest_pose());
  for (int k = 0; k < 3; ++k) {
    const SynthFrame& f = synth.step();
    CHECK(f.network.error == ForwardError::non_finite_output);
    for (double v : f.pose) CHECK(std::isfinite(v));
  }

  // C ABI: a status and a message, the outputs untouched, and no allocation on the way.
  frethand_model* model = nullptr;
  frethand_synth* s = nullptr;
  REQUIRE(frethand_model_load_memory(broken.data(), broken.size(), &model) == FRETHAND_OK);
  REQUIRE(frethand_synth_create(model, nullptr, &s) == FRETHAND_OK);
  REQUIRE(frethand_synth_schedule_note(s, n.string, n.fret, n.onset, n.duration) == FRETHAND_OK);
  REQUIRE(frethand_synth_start(s) == FRETHAND_OK);
  float pose[FRETHAND_POSE_SIZE];
  std::fill(std::begin(pose), std::end(pose), 7.f);
  double time = -1;
  const long before = counting_new::allocations.load();
  for (int k = 0; k < 10; ++k)
    CHECK(frethand_synth_step(s, pose, FRETHAND_POSE_SIZE, nullptr, 0, nullptr, 0, &time) ==
          FRETHAND_ERROR_NETWORK);
  CHECK(counting_new::allocations.load() == before);
  CHECK(pose[0] == 7.f);
  CHECK(time == -1);
  const std::string text = frethand_last_error();
  CHECK(text.find("frame 9") != std::string::npos);
  CHECK(text.find("not finite") != std::string::npos);
  CHECK(std::string(frethand_status_name(FRETHAND_ERROR_NETWORK)) == "FRETHAND_ERROR_NETWORK");
  frethand_synth_destroy(s);
  frethand_model_destroy(model);
}

TEST_CASE("frethand_frame_count is the library's frame rule") {
  CHECK(frethand_frame_count(0, 60) == 1);
  CHECK(frethand_frame_count(1, 60) == 61);
  CHECK(frethand_frame_count(1.001, 60) == 62);
  CHECK(frethand_frame_count(2.25, 30) == frame_count(2.25, 30));
  CHECK(frethand_frame_count(-1, 60) == 0);
  CHECK(frethand_frame_count(1, 0) == 0);
  CHECK(frethand_frame_count(NAN, 60) == 0);
}

TEST_CASE("skeleton queries agree with hand.hpp and engine_skeleton.hpp") {
  CHECK(std::string(frethand_version()) == FRETHAND_VERSION_STRING);
  CHECK(frethand_abi_version() == FRETHAND_C_ABI_VERSION);
  CHECK(FRETHAND_JOINT_COUNT == kJointCount);
  CHECK(FRETHAND_POSE_SIZE == kPoseSize);
  CHECK(FRETHAND_MAX_STRINGS == kMaxStrings);
  CHECK(frethand_joint_parent(0) == -1);
  for (int j = 1; j < kJointCount; ++j) CHECK(frethand_joint_parent(j) == kParent[j]);
  CHECK(std::string(frethand_joint_name(index_mcp, FRETHAND_NAMING_UNITY)) == "LeftIndexProximal");
  CHECK(std::string(frethand_joint_name(little_dip, FRETHAND_NAMING_UE5)) == "pinky_03_l");
  CHECK(std::string(frethand_joint_name(thumb_cmc, FRETHAND_NAMING_MIXAMO)) == "LeftHandThumb1");
  frethand_synth_options o;
  frethand_synth_options_default(&o);
  o.hand_length = 0.2;
  Handles h(kModel, &o);
  float offsets[FRETHAND_BONE_OFFSET_FLOATS];
  REQUIRE(frethand_synth_bone_offsets(h.synth, offsets, FRETHAND_BONE_OFFSET_FLOATS) ==
          FRETHAND_OK);
  // Rest-pose FK of the same hand: each joint's distance from its parent is the bone length.
  const HandSkeleton hand = HandSkeleton::from_hand_length(0.2);
  const HandFrames rest = forward_kinematics(hand, Pose{});
  for (int j = 1; j < kJointCount; ++j) {
    const Vec3 bone = rest.position[j] - rest.position[kParent[j]];
    const double length =
        std::sqrt(offsets[3 * j] * offsets[3 * j] + offsets[3 * j + 1] * offsets[3 * j + 1] +
                  offsets[3 * j + 2] * offsets[3 * j + 2]);
    CHECK(length == doctest::Approx(glm::length(bone)).epsilon(1e-6));
  }
  for (int i = 0; i < 3; ++i) CHECK(offsets[i] == 0.0f);
}

namespace {
const std::string kDemoTab = FRETHAND_SOURCE_DIR "/examples/tabs/demo.txt";

// The demo tab through frethand_tab_read_memory, as a browser hands over a file's bytes.
frethand_tab* read_demo_tab() {
  const std::vector<unsigned char> bytes = bytes_of(kDemoTab);
  frethand_tab* tab = nullptr;
  REQUIRE(frethand_tab_read_memory(bytes.data(), bytes.size(), "demo.txt", 0, -1, 0, &tab) ==
          FRETHAND_OK);
  return tab;
}
} // namespace

TEST_CASE("a tab read from memory lists the reader's notes and plays as the same file loaded") {
  const std::string path = kDemoTab;
  frethand_tab* tab = read_demo_tab();
  Score score = played_order(io::read_score(path));
  score.sort_notes();
  REQUIRE(frethand_tab_note_count(tab) == score.notes.size());
  std::vector<frethand_note> notes(score.notes.size());
  CHECK(frethand_tab_notes(tab, notes.data(), notes.size() - 1) == FRETHAND_ERROR_BUFFER_SIZE);
  REQUIRE(frethand_tab_notes(tab, notes.data(), notes.size()) == FRETHAND_OK);
  for (std::size_t i = 0; i < notes.size(); ++i) {
    CAPTURE(i);
    CHECK(notes[i].onset == score.notes[i].onset);
    CHECK(notes[i].duration == score.notes[i].duration);
    CHECK(notes[i].string == score.notes[i].string);
    CHECK(notes[i].fret == score.notes[i].fret);
    CHECK(notes[i].finger == score.notes[i].finger.value_or(-1));
  }
  CHECK(frethand_tab_end_time(tab) == score.end_time());
  int32_t tuning[8] = {};
  REQUIRE(frethand_tab_tuning(tab, tuning, 8) == score.tuning.size());
  for (std::size_t s = 0; s < score.tuning.size(); ++s) CHECK(tuning[s] == score.tuning[s]);

  Handles from_memory, from_file;
  REQUIRE(frethand_synth_schedule_tab(from_memory.synth, tab) == FRETHAND_OK);
  REQUIRE(frethand_synth_load_tab(from_file.synth, path.c_str(), 0, -1, nullptr) == FRETHAND_OK);
  REQUIRE(frethand_synth_start(from_memory.synth) == FRETHAND_OK);
  REQUIRE(frethand_synth_start(from_file.synth) == FRETHAND_OK);
  for (int k = 0; k < 240; ++k) {
    float a[FRETHAND_POSE_SIZE], b[FRETHAND_POSE_SIZE];
    REQUIRE(step(from_memory.synth, a, nullptr, nullptr) == FRETHAND_OK);
    REQUIRE(step(from_file.synth, b, nullptr, nullptr) == FRETHAND_OK);
    REQUIRE(std::memcmp(a, b, sizeof a) == 0);
  }
  frethand_tab_destroy(tab);

  // Bad bytes: the reader's own line, under the name given.
  const std::string broken = "<?xml version=\"1.0\"?>\n<score-partwise><part>\n";
  CHECK(frethand_tab_read_memory(broken.data(), broken.size(), "broken.musicxml", 0, -1, 0, &tab) ==
        FRETHAND_ERROR_BAD_TAB);
  CHECK(std::string(frethand_last_error()).rfind("broken.musicxml:", 0) == 0);
  const std::vector<unsigned char> bytes = bytes_of(path);
  CHECK(frethand_tab_read_memory(bytes.data(), bytes.size(), nullptr, 0, -1, 0, &tab) ==
        FRETHAND_ERROR_NULL_ARGUMENT);
  CHECK(frethand_tab_read_memory(bytes.data(), bytes.size(), "demo.txt", 0, -1, 8, &tab) ==
        FRETHAND_ERROR_INVALID_ARGUMENT);
  CHECK(frethand_tab_note_count(nullptr) == 0);
}

TEST_CASE("a tab with a capo gives the frets the hand presses, from the nut") {
  // capo.atex: the capo at fret 3, frets written from it; open strings under it stay open.
  const std::string path = FRETHAND_FIXTURE_DIR "/io/oracle/capo.atex";
  const std::vector<unsigned char> bytes = bytes_of(path);
  frethand_tab* tab = nullptr;
  REQUIRE(frethand_tab_read_memory(bytes.data(), bytes.size(), "capo.atex", 0, -1, 0, &tab) ==
          FRETHAND_OK);
  Score score = played_order(io::read_score(path));
  score.sort_notes();
  REQUIRE(score.track_capos == std::vector<int>{3});
  REQUIRE(frethand_tab_note_count(tab) == score.notes.size());
  std::vector<frethand_note> notes(score.notes.size());
  REQUIRE(frethand_tab_notes(tab, notes.data(), notes.size()) == FRETHAND_OK);
  std::size_t open = 0;
  for (std::size_t i = 0; i < notes.size(); ++i) {
    CAPTURE(i);
    CHECK(notes[i].string == score.notes[i].string);
    CHECK(notes[i].fret == (score.notes[i].fret ? score.notes[i].fret + 3 : 0));
    open += score.notes[i].fret == 0;
  }
  CHECK(open > 0);
  frethand_tab_destroy(tab);
}

TEST_CASE("notes with only a pitch are placed on strings, those without a place counted") {
  // C3 as a pitch; A0 lies below the guitar's lowest string.
  const std::string json =
      R"({"tuning":[64,59,55,50,45,40],"track_tunings":[],"tempo_bpm":120,"played_bars":[],)"
      R"("notes":[{"pitch":48,"onset":0,"duration":0.5,"finger":null,"track":0,"bar":-1,)"
      R"("techniques":[]},{"pitch":21,"onset":0.5,"duration":0.5,"finger":null,"track":0,)"
      R"("bar":-1,"techniques":[]}]})";
  frethand_tab* tab = nullptr;
  REQUIRE(frethand_tab_read_memory(json.data(), json.size(), "pitches.notes.json", 0, -1, 0,
                                   &tab) == FRETHAND_OK);
  REQUIRE(frethand_tab_note_count(tab) == 1);
  frethand_note note{};
  REQUIRE(frethand_tab_notes(tab, &note, 1) == FRETHAND_OK);
  CHECK(note.string == 5); // C3: the A string's third fret
  CHECK(note.fret == 3);
  CHECK(frethand_tab_dropped_note_count(tab) == 1);
  CHECK(frethand_tab_dropped_note_count(nullptr) == 0);
  Handles h;
  CHECK(frethand_synth_dropped_note_count(h.synth) == 0);
  REQUIRE(frethand_synth_schedule_tab(h.synth, tab) == FRETHAND_OK);
  CHECK(frethand_synth_dropped_note_count(h.synth) == 1);
  REQUIRE(frethand_synth_load_tab(h.synth, kDemoTab.c_str(), 0, -1, nullptr) == FRETHAND_OK);
  CHECK(frethand_synth_dropped_note_count(h.synth) == 0);
  CHECK(frethand_synth_dropped_note_count(nullptr) == 0);
  frethand_tab_destroy(tab);
}

TEST_CASE("the procedural synthesizer plays perform_procedural's frames; evaluation and glTF of "
          "a take match the C++ API") {
  const std::string path = kDemoTab;
  frethand_tab* tab = read_demo_tab();
  Score score = played_order(io::read_score(path));
  Fretboard board;
  board.tuning = score.tuning;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  ProceduralOptions po;
  po.seed = 7;
  const std::vector<Pose> expected = perform_procedural(score, board, hand, po).poses;

  frethand_synth* synth = nullptr;
  REQUIRE(frethand_synth_create_procedural(nullptr, 7, &synth) == FRETHAND_OK);
  float pose[FRETHAND_POSE_SIZE], rot[FRETHAND_ROTATION_FLOATS], tips[FRETHAND_FINGERTIP_FLOATS];
  CHECK(step(synth, pose, rot, tips) == FRETHAND_ERROR_STATE); // not started
  REQUIRE(frethand_synth_schedule_tab(synth, tab) == FRETHAND_OK);
  REQUIRE(frethand_synth_start(synth) == FRETHAND_OK);
  CHECK(frethand_synth_schedule_note(synth, 1, 3, 0, 1) == FRETHAND_ERROR_STATE);
  CHECK(frethand_synth_start_from_pose(synth, pose, FRETHAND_POSE_SIZE) == FRETHAND_ERROR_STATE);
  std::vector<float> played;
  for (std::size_t k = 0; k < expected.size() + 2; ++k) {
    CAPTURE(k);
    double time = -1;
    REQUIRE(frethand_synth_step(synth, pose, FRETHAND_POSE_SIZE, rot, FRETHAND_ROTATION_FLOATS,
                                tips, FRETHAND_FINGERTIP_FLOATS, &time) == FRETHAND_OK);
    CHECK(time == doctest::Approx(static_cast<double>(k) / 60));
    const Pose& p = expected[std::min(k, expected.size() - 1)]; // the last frame held
    SynthFrame cpp;
    cpp.pose = p;
    check_frame(cpp, pose, rot, tips, hand);
    if (k < expected.size()) played.insert(played.end(), pose, pose + FRETHAND_POSE_SIZE);
  }
  frethand_synth_destroy(synth);

  std::vector<Pose> as_floats(expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k)
    for (int i = 0; i < kPoseSize; ++i) as_floats[k][i] = played[k * kPoseSize + i];
  const EvaluationResult cpp = evaluate_poses(as_floats, 60, score, board, hand, table2_limits());
  frethand_evaluation e{};
  REQUIRE(frethand_tab_evaluate(tab, played.data(), expected.size(), 60, 0.193, &e) == FRETHAND_OK);
  CHECK(e.f1 == cpp.accuracy.f1());
  CHECK(e.f1 > 0.8);
  CHECK(e.micro_recall == cpp.accuracy.micro_recall());
  CHECK(e.max_penetration == cpp.max_penetration);
  // Counted as `frethand eval` counts the double poses: float rounding past a limit is none.
  CHECK(e.joint_limit_violations ==
        evaluate_poses(expected, 60, score, board, hand, table2_limits()).joint_limit_violations);
  CHECK(frethand_tab_evaluate(tab, played.data(), 0, 60, 0.193, &e) ==
        FRETHAND_ERROR_INVALID_ARGUMENT);

  const std::string glb = "c_api_take.glb";
  REQUIRE(frethand_tab_write_gltf(tab, played.data(), expected.size(), 60, 0.193,
                                  FRETHAND_NAMING_UNITY, glb.c_str()) == FRETHAND_OK);
  const std::vector<unsigned char> written = bytes_of(glb);
  REQUIRE(written.size() > 1000);
  CHECK(std::string(written.begin(), written.begin() + 4) == "glTF");
  CHECK(std::string(written.begin(), written.end()).find("LeftHand") != std::string::npos);
  std::remove(glb.c_str());
  CHECK(frethand_tab_write_gltf(tab, played.data(), expected.size(), 60, 0.193, 9, glb.c_str()) ==
        FRETHAND_ERROR_INVALID_ARGUMENT);
  CHECK(frethand_tab_write_gltf(tab, played.data(), expected.size(), 60, 0.193, 0,
                                "no-such-dir/take.glb") == FRETHAND_ERROR_IO);
  frethand_tab_destroy(tab);
}

TEST_CASE("models load with half-precision weights; a flag that names nothing is refused") {
  const std::vector<unsigned char> bytes = bytes_of(kModel);
  frethand_model* half = nullptr;
  REQUIRE(frethand_model_load_file_with(kModel.c_str(), FRETHAND_MODEL_HALF_WEIGHTS, &half) ==
          FRETHAND_OK);
  frethand_synth* synth = nullptr;
  REQUIRE(frethand_synth_create(half, nullptr, &synth) == FRETHAND_OK);
  frethand_synth_destroy(synth);
  frethand_model_destroy(half);
  half = nullptr;
  CHECK(frethand_model_load_memory_with(bytes.data(), bytes.size(), FRETHAND_MODEL_HALF_WEIGHTS,
                                        &half) == FRETHAND_OK);
  frethand_model_destroy(half);
  frethand_model* none = nullptr;
  CHECK(frethand_model_load_file_with(kModel.c_str(), 2, &none) == FRETHAND_ERROR_INVALID_ARGUMENT);
  CHECK(std::string(frethand_last_error()).find("flags 0x2") != std::string::npos);
  CHECK(frethand_model_load_memory_with(bytes.data(), bytes.size(), 0x80000001u, &none) ==
        FRETHAND_ERROR_INVALID_ARGUMENT);
  CHECK(none == nullptr);
}

TEST_CASE("the picking hand through the C ABI: PickingHand's frames, engine-frame rotations and "
          "plectrum, no allocation per frame") {
  frethand_tab* tab = read_demo_tab();
  const Score score = played_order(io::read_score(kDemoTab));
  Fretboard board;
  board.tuning = score.tuning;
  const HandSkeleton hand = HandSkeleton::from_hand_length();
  const std::array<Vec3, kJointCount> offsets = engine_bone_offsets(hand, HandSide::picking);
  for (const int mode : {FRETHAND_PICKING_PICK, FRETHAND_PICKING_FINGERS}) {
    CAPTURE(mode);
    PickingOptions po;
    po.mode = static_cast<PickingMode>(mode);
    const PickingHand cpp(score, board, hand, po);
    frethand_picking* picking = nullptr;
    REQUIRE(frethand_picking_create(tab, mode, 60, 0.193, &picking) == FRETHAND_OK);
    CHECK(frethand_picking_mode_of(picking) == mode);
    REQUIRE(frethand_picking_frame_count(picking) == cpp.frame_count());
    float pose[FRETHAND_POSE_SIZE], rot[FRETHAND_ROTATION_FLOATS],
        plectrum[FRETHAND_PLECTRUM_FLOATS];
    const long before = counting_new::allocations.load();
    double worst_rotation = 0, worst_plectrum = 0;
    bool poses_equal = true;
    for (std::size_t k = 0; k < cpp.frame_count(); k += 7) {
      REQUIRE(frethand_picking_frame(picking, k, pose, FRETHAND_POSE_SIZE, rot,
                                     FRETHAND_ROTATION_FLOATS, plectrum,
                                     FRETHAND_PLECTRUM_FLOATS) == FRETHAND_OK);
      Pose p;
      RightHandFrame seen;
      cpp.frame(k, p, &seen);
      for (int i = 0; i < kPoseSize; ++i) poses_equal &= pose[i] == static_cast<float>(p[i]);
      // The picking frame is the engine frame: the rotations are FK's own local ones.
      const EngineLocalPose local =
          engine_local_pose(forward_kinematics(hand, p), offsets, HandSide::picking);
      for (int j = 0; j < kJointCount; ++j) {
        const Quat q = matrix_to_quat(local.rotation[j]);
        const double d = std::abs(q.x * rot[4 * j] + q.y * rot[4 * j + 1] + q.z * rot[4 * j + 2] +
                                  q.w * rot[4 * j + 3]);
        worst_rotation = std::max(worst_rotation, 1 - d); // |<q, c>| = 1: the same rotation
      }
      if (mode == FRETHAND_PICKING_PICK) {
        const Vec3 grip = mirror_to_engine(seen.plectrum_grip),
                   tip = mirror_to_engine(seen.plectrum_tip);
        for (int i = 0; i < 3; ++i)
          worst_plectrum = std::max({worst_plectrum, std::abs(plectrum[i] - grip[i]),
                                     std::abs(plectrum[3 + i] - tip[i])});
        // The plectrum turns with the wrist: its rotation carries the wrist's frame.
        const Quat w = matrix_to_quat(local.rotation[wrist]);
        CHECK(std::abs(w.x * plectrum[6] + w.y * plectrum[7] + w.z * plectrum[8] +
                       w.w * plectrum[9]) == doctest::Approx(1).epsilon(1e-6));
      } else {
        CHECK(plectrum[0] == 0.0f);
        CHECK(plectrum[9] == 1.0f);
      }
    }
    CHECK(counting_new::allocations.load() == before);
    CHECK(poses_equal);
    CHECK(worst_rotation < 1e-6);
    CHECK(worst_plectrum < 1e-6);
    float offs[FRETHAND_BONE_OFFSET_FLOATS];
    REQUIRE(frethand_picking_bone_offsets(picking, offs, FRETHAND_BONE_OFFSET_FLOATS) ==
            FRETHAND_OK);
    for (int j = 0; j < kJointCount; ++j)
      for (int i = 0; i < 3; ++i) CHECK(offs[3 * j + i] == static_cast<float>(offsets[j][i]));
    CHECK(frethand_picking_frame(picking, 0, pose, 3, nullptr, 0, nullptr, 0) ==
          FRETHAND_ERROR_BUFFER_SIZE);
    frethand_picking_destroy(picking);
  }
  CHECK(std::string(frethand_picking_joint_name(0, FRETHAND_NAMING_UNITY)) == "RightHand");
  CHECK(std::string(frethand_picking_joint_name(5, FRETHAND_NAMING_UE5)) == "index_01_r");
  CHECK(frethand_picking_joint_name(21, 0) == nullptr);
  frethand_picking* none = nullptr;
  CHECK(frethand_picking_create(tab, 3, 60, 0.193, &none) == FRETHAND_ERROR_INVALID_ARGUMENT);
  CHECK(frethand_picking_create(nullptr, 0, 60, 0.193, &none) == FRETHAND_ERROR_NULL_ARGUMENT);
  CHECK(none == nullptr);
  CHECK(frethand_picking_frame(nullptr, 0, nullptr, 0, nullptr, 0, nullptr, 0) ==
        FRETHAND_ERROR_NULL_ARGUMENT);
  CHECK(frethand_picking_mode_of(nullptr) == -1);
  frethand_tab_destroy(tab);
}
