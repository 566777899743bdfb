// Synthetic training takes (paper §4.2 and §5.1) and the file format they are stored in
// (docs/take_format.md): one directory per take holding .npy arrays and a JSON header, so that
// numpy alone loads them.
//
// make_take_variants() is the whole data pipeline for one repertoire take:
//   procedural performer at 120 fps (the capture rate) -> capture-like noise (capture.hpp)
//   -> clean-up: Algorithms 1 and 2, Savitzky-Golay, IK (cleanup.hpp) -> 60 fps
//   -> augmentation (repertoire.hpp): original, speed, reverse, speed+reverse
//   -> per frame: FK fingertips, goal features (goals.hpp), labels (cleanup::label_frame).
// Without capture (PipelineOptions::capture false) the performer plays at 60 fps and its motion
// is both the poses and the truth: no noise and no clean-up, the cheap way to draw much data.
// write_take() writes one variant. Offline code: it allocates.
#pragma once

#include <frethand/data/capture.hpp>
#include <frethand/data/cleanup.hpp>
#include <frethand/data/repertoire.hpp>
#include <frethand/eval/metrics.hpp>
#include <frethand/perform/procedural.hpp>
#include <frethand/plan/goals.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace frethand::takes {

constexpr int kFormatVersion = 1;

// ---- .npy (NumPy format version 1.0, little-endian, C order) ----

template <class T> struct NpyType;
template <> struct NpyType<float> { static constexpr const char* descr = "<f4"; };
template <> struct NpyType<double> { static constexpr const char* descr = "<f8"; };
template <> struct NpyType<std::int32_t> { static constexpr const char* descr = "<i4"; };
template <> struct NpyType<std::int8_t> { static constexpr const char* descr = "|i1"; };

inline bool little_endian() {
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// Writes `data` (C order) with `shape` to `path`.
template <class T>
void write_npy(const std::filesystem::path& path, const std::vector<T>& data,
               const std::vector<std::size_t>& shape) {
  std::size_t count = 1;
  for (std::size_t d : shape) count *= d;
  if (count != data.size()) throw std::invalid_argument("write_npy: shape does not match data");
  if (sizeof(T) > 1 && !little_endian())
    throw std::runtime_error("write_npy: big-endian hosts are not supported");
  std::string dims;
  for (std::size_t d : shape) dims += std::to_string(d) + ",";
  if (shape.size() > 1) dims.pop_back(); // (n,) for one dimension, (a,b) otherwise
  std::string header = std::string("{'descr': '") + NpyType<T>::descr +
                       "', 'fortran_order': False, 'shape': (" + dims + "), }";
  // Magic (6) + version (2) + header length (2) + header, padded with spaces to a multiple of
  // 64 bytes and ended by a newline.
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header += '\n';
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  const auto len = static_cast<std::uint16_t>(header.size());
  const char head[10] = {'\x93',
                         'N',
                         'U',
                         'M',
                         'P',
                         'Y',
                         1,
                         0,
                         static_cast<char>(len & 0xFF),
                         static_cast<char>(len >> 8)};
  out.write(head, 10);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(reinterpret_cast<const char*>(data.data()),
            static_cast<std::streamsize>(data.size() * sizeof(T)));
  if (!out) throw std::runtime_error("write failed: " + path.string());
}

// ---- One take variant in memory ----

struct TakeRecord {
  std::string name;         // directory name: <source>__<augmentation>
  std::string source;       // the repertoire take it comes from
  std::string kind;         // repertoire kind
  std::string augmentation; // original, speed, reverse, speed+reverse
  repertoire::Split split = repertoire::Split::train;
  std::uint64_t seed = 0;
  double bpm = 0;
  int key = -1;
  double fps = 60;
  Score score;
  std::vector<Pose> poses;       // cleaned poses (the training data)
  std::vector<Pose> truth_poses; // the noise-free performance, same augmentation
  // The clean-up's input and decisions at the capture rate (original variant of a captured take
  // only; empty otherwise): captured and true fingertips, the adjusted targets, contact windows.
  double capture_fps = 0; // 0: no capture arrays
  std::vector<Fingertips> capture_fingertips, capture_truth_fingertips, capture_targets;
  std::vector<std::int32_t> capture_contacts; // (finger 1..4, begin, end) triples
  // Clean-up quality of the source take (120 fps, before augmentation); none without capture.
  bool captured = true;
  cleanup::ContactScore contact_score;
  double max_ik_error = 0;
  Vec3 board_offset{0.0}, board_tilt{0.0};
};

struct PipelineOptions {
  double capture_fps = 120; // the paper's capture rate
  double training_fps = 60; // downsampled for training (§5.1)
  CaptureNoise noise;
  cleanup::CleanupParams cleanup;
  // Which variants to write, of original, speed, reverse, speed+reverse (§5.1).
  std::vector<std::string> variants = {"original", "speed", "reverse", "speed+reverse"};
  // false: no capture noise and no clean-up; the performer plays at training_fps.
  bool capture = true;
};

inline bool is_variant_name(const std::string& v) {
  return v == "original" || v == "speed" || v == "reverse" || v == "speed+reverse";
}

// The source take's variants named in opt.variants, in the order original, speed, reverse,
// speed+reverse.
inline std::vector<TakeRecord> make_take_variants(const repertoire::TakeSpec& spec,
                                                  const Fretboard& board, const HandSkeleton& hand,
                                                  const PipelineOptions& opt = {}) {
  for (const std::string& v : opt.variants)
    if (!is_variant_name(v)) throw std::invalid_argument("unknown take variant '" + v + "'");
  const auto wanted = [&](const char* v) {
    return std::find(opt.variants.begin(), opt.variants.end(), v) != opt.variants.end();
  };
  ProceduralOptions perform;
  perform.fps = opt.capture ? opt.capture_fps : opt.training_fps;
  const Performance perf = perform_procedural(spec.score, board, hand, perform);
  if (perf.poses.size() < 8) throw std::runtime_error(spec.name + ": performance too short");

  TakeRecord base;
  base.source = spec.name;
  base.kind = spec.kind;
  base.split = spec.split;
  base.seed = spec.seed;
  base.bpm = spec.bpm;
  base.key = spec.key;
  base.fps = opt.training_fps;
  base.score = spec.score;
  base.captured = opt.capture;

  using repertoire::MotionTake;
  MotionTake cleaned{spec.score, opt.training_fps, perf.poses}, truth = cleaned;
  CaptureTake cap;
  cleanup::CleanupResult clean;
  if (opt.capture) {
    cap = simulate_capture(perf.poses, opt.capture_fps, hand, opt.noise, derive_seed(spec.seed, 1));
    clean = cleanup::clean_take(cap.poses, cap.fingertips, board, hand, opt.cleanup);
    for (int f = 1; f <= kFingerCount; ++f)
      base.contact_score += cleanup::score_contacts(
          cleanup::true_contact_windows(cap.truth_fingertips, f, board, hand),
          clean.contacts[static_cast<std::size_t>(f - 1)].windows);
    base.max_ik_error = clean.max_ik_error;
    base.board_offset = cap.board_offset;
    base.board_tilt = cap.board_tilt;
    cleaned.poses = repertoire::resample_motion(clean.poses, opt.capture_fps, opt.training_fps);
    truth.poses = repertoire::resample_motion(cap.truth_poses, opt.capture_fps, opt.training_fps);
  }
  const auto variant = [&](const char* aug, const MotionTake& c, const MotionTake& t) {
    TakeRecord r = base;
    r.augmentation = aug;
    r.name = spec.name + "__" + aug;
    for (char& ch : r.name)
      if (ch == '+') ch = '_';
    r.score = c.score;
    r.poses = c.poses;
    r.truth_poses = t.poses;
    return r;
  };
  std::vector<TakeRecord> out;
  if (wanted("original")) {
    out.push_back(variant("original", cleaned, truth));
    TakeRecord& original = out.back();
    if (opt.capture) {
      original.capture_fps = opt.capture_fps;
      original.capture_fingertips = cap.fingertips;
      original.capture_truth_fingertips = cap.truth_fingertips;
      original.capture_targets = clean.targets;
      for (int f = 1; f <= kFingerCount; ++f)
        for (const cleanup::ContactWindow& w :
             clean.contacts[static_cast<std::size_t>(f - 1)].windows)
          for (std::size_t v : {static_cast<std::size_t>(f), w.begin, w.end})
            original.capture_contacts.push_back(static_cast<std::int32_t>(v));
    }
  }
  // One warp seed for the cleaned and the true motion, so both get the same warp.
  const std::uint64_t warp = derive_seed(spec.seed, 2), warp_rev = derive_seed(spec.seed, 3);
  if (wanted("speed"))
    out.push_back(variant("speed", repertoire::speed_scale_take(cleaned, warp),
                          repertoire::speed_scale_take(truth, warp)));
  if (wanted("reverse") || wanted("speed+reverse")) {
    const MotionTake rc = repertoire::reverse_take(cleaned), rt = repertoire::reverse_take(truth);
    if (wanted("reverse")) out.push_back(variant("reverse", rc, rt));
    if (wanted("speed+reverse"))
      out.push_back(variant("speed+reverse", repertoire::speed_scale_take(rc, warp_rev),
                            repertoire::speed_scale_take(rt, warp_rev)));
  }
  return out;
}

// Per-frame arrays derived from a record's poses and score.
struct TakeArrays {
  std::size_t frames = 0;
  std::vector<float> poses, truth_poses, fingertips, goals;
  std::vector<std::int8_t> labels, label_fingers, goal_frets, goal_fingers, hand_position;
  std::vector<double> notes;
  NoteAccuracy label_accuracy; // labels against the goal sets (metrics.hpp)
};

inline TakeArrays take_arrays(const TakeRecord& r, const Fretboard& board, const HandSkeleton& hand,
                              double contact_height, double label_threshold) {
  TakeArrays a;
  a.frames = r.poses.size();
  const auto strings = static_cast<std::size_t>(kGoalStrings);
  const Fingering fingering = plan_fingering(r.score);
  const GoalTrack goals(r.score, r.fps, 0.0, &fingering);
  a.goals.resize(a.frames * kGoalFeaturesPerFrame);
  a.goal_fingers.resize(a.frames * strings);
  a.hand_position.resize(a.frames);
  a.labels.resize(a.frames * strings);
  a.label_fingers.resize(a.frames * strings);
  a.goal_frets.resize(a.frames * strings);
  for (std::size_t k = 0; k < a.frames; ++k) {
    const Pose& p = r.poses[k];
    const Pose& t = k < r.truth_poses.size() ? r.truth_poses[k] : p;
    for (int i = 0; i < kPoseSize; ++i) {
      a.poses.push_back(static_cast<float>(p[static_cast<std::size_t>(i)]));
      a.truth_poses.push_back(static_cast<float>(t[static_cast<std::size_t>(i)]));
    }
    const Fingertips tips = fingertips_of(forward_kinematics(hand, p));
    for (const Vec3& v : tips)
      for (int c = 0; c < 3; ++c) a.fingertips.push_back(static_cast<float>(v[c]));
    goals.frame_features(k, board, a.goals.data() + k * kGoalFeaturesPerFrame);
    const cleanup::FrameLabel label =
        cleanup::label_frame(tips, board, contact_height, label_threshold);
    for (std::size_t s = 0; s < strings; ++s) {
      a.labels[k * strings + s] = static_cast<std::int8_t>(label.frets.fret[s]);
      a.label_fingers[k * strings + s] = static_cast<std::int8_t>(label.finger[s]);
      a.goal_frets[k * strings + s] = static_cast<std::int8_t>(goals.at(k).fret[s]);
      a.goal_fingers[k * strings + s] = static_cast<std::int8_t>(goals.fingers_at(k).finger[s]);
    }
    a.hand_position[k] = static_cast<std::int8_t>(goals.fingers_at(k).position);
    a.label_accuracy.add(goals.at(k), label.frets);
  }
  for (const Note& n : r.score.notes) {
    a.notes.push_back(n.string);
    a.notes.push_back(n.fret);
    a.notes.push_back(n.onset);
    a.notes.push_back(n.duration);
  }
  return a;
}

inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Writes one take variant into dir/<record.name>/ and returns the arrays it wrote.
inline TakeArrays write_take(const std::filesystem::path& dir, const TakeRecord& r,
                             const Fretboard& board, const HandSkeleton& hand,
                             const cleanup::CleanupParams& params = {}) {
  const double contact_height = cleanup::contact_height(params, board, hand);
  TakeArrays a = take_arrays(r, board, hand, contact_height, params.label_threshold);
  const std::filesystem::path d = dir / r.name;
  std::filesystem::create_directories(d);
  const std::size_t n = a.frames, s = kGoalStrings;
  write_npy(d / "poses.npy", a.poses, {n, kPoseSize});
  write_npy(d / "truth_poses.npy", a.truth_poses, {n, kPoseSize});
  write_npy(d / "fingertips.npy", a.fingertips, {n, kFingerCount, 3});
  write_npy(d / "goals.npy", a.goals, {n, kGoalFeaturesPerFrame});
  write_npy(d / "labels.npy", a.labels, {n, s});
  write_npy(d / "label_fingers.npy", a.label_fingers, {n, s});
  write_npy(d / "goal_frets.npy", a.goal_frets, {n, s});
  write_npy(d / "goal_fingers.npy", a.goal_fingers, {n, s});
  write_npy(d / "hand_position.npy", a.hand_position, {n});
  write_npy(d / "notes.npy", a.notes, {r.score.notes.size(), 4});
  const bool has_capture = !r.capture_fingertips.empty();
  if (has_capture) {
    const auto flat = [](const std::vector<Fingertips>& tips) {
      std::vector<float> v;
      for (const Fingertips& t : tips)
        for (const Vec3& p : t)
          for (int c = 0; c < 3; ++c) v.push_back(static_cast<float>(p[c]));
      return v;
    };
    const std::size_t m = r.capture_fingertips.size();
    write_npy(d / "capture_fingertips.npy", flat(r.capture_fingertips), {m, kFingerCount, 3});
    write_npy(d / "capture_truth_fingertips.npy", flat(r.capture_truth_fingertips),
              {m, kFingerCount, 3});
    write_npy(d / "capture_targets.npy", flat(r.capture_targets), {m, kFingerCount, 3});
    write_npy(d / "capture_contacts.npy", r.capture_contacts, {r.capture_contacts.size() / 3, 3});
  }

  std::ostringstream j;
  const auto vec = [](const Vec3& v) {
    return "[" + json_number(v.x) + ", " + json_number(v.y) + ", " + json_number(v.z) + "]";
  };
  j << "{\n  \"format\": \"frethand-take\",\n  \"version\": " << kFormatVersion << ",\n"
    << "  \"name\": \"" << r.name << "\",\n  \"source\": \"" << r.source << "\",\n"
    << "  \"kind\": \"" << r.kind << "\",\n  \"augmentation\": \"" << r.augmentation << "\",\n"
    << "  \"split\": \"" << repertoire::split_name(r.split) << "\",\n"
    << "  \"seed\": " << r.seed << ",\n  \"fps\": " << json_number(r.fps) << ",\n"
    << "  \"frames\": " << n << ",\n  \"bpm\": " << json_number(r.bpm) << ",\n"
    << "  \"key\": "
    << (r.key >= 0 ? "\"" + std::string(repertoire::kKeyNames[r.key]) + "\"" : "null")
    << ",\n  \"notes\": " << r.score.notes.size() << ",\n"
    << "  \"contact_height\": " << json_number(contact_height) << ",\n"
    << "  \"label_threshold\": " << json_number(params.label_threshold) << ",\n"
    << "  \"hand_length\": " << json_number(hand.hand_length) << ",\n"
    << "  \"pad_radius\": " << json_number(hand.pad_radius) << ",\n"
    << "  \"fretboard\": {\"scale_length\": " << json_number(board.scale_length)
    << ", \"fret_count\": " << board.fret_count
    << ", \"nut_string_spread\": " << json_number(board.nut_string_spread)
    << ", \"bridge_string_spread\": " << json_number(board.bridge_string_spread)
    << ", \"goal_fraction_behind_fret\": " << json_number(board.goal_fraction_behind_fret) << "},\n"
    << "  \"capture\": ";
  if (r.captured)
    j << "{\"board_offset\": " << vec(r.board_offset) << ", \"board_tilt\": " << vec(r.board_tilt)
      << "},\n  \"cleanup\": {\"contact_precision\": " << json_number(r.contact_score.precision())
      << ", \"contact_recall\": " << json_number(r.contact_score.recall())
      << ", \"contact_frame_precision\": " << json_number(r.contact_score.frame_precision())
      << ", \"contact_frame_recall\": " << json_number(r.contact_score.frame_recall())
      << ", \"max_ik_error\": " << json_number(r.max_ik_error) << "},\n";
  else
    j << "null,\n  \"cleanup\": null,\n";
  j << "  \"labels_vs_goals\": {\"precision\": " << json_number(a.label_accuracy.precision())
    << ", \"recall\": " << json_number(a.label_accuracy.recall())
    << ", \"f1\": " << json_number(a.label_accuracy.f1()) << "},\n"
    << "  \"arrays\": {\"poses\": [" << n << ", " << kPoseSize << "], \"truth_poses\": [" << n
    << ", " << kPoseSize << "], \"fingertips\": [" << n << ", " << kFingerCount
    << ", 3], \"goals\": [" << n << ", " << kGoalFeaturesPerFrame << "], \"labels\": [" << n << ", "
    << kGoalStrings << "], \"label_fingers\": [" << n << ", " << kGoalStrings
    << "], \"goal_frets\": [" << n << ", " << kGoalStrings << "], \"goal_fingers\": [" << n << ", "
    << kGoalStrings << "], \"hand_position\": [" << n << "], \"notes\": [" << r.score.notes.size()
    << ", 4]";
  if (has_capture) {
    const std::size_t m = r.capture_fingertips.size();
    j << ", \"capture_fingertips\": [" << m << ", 4, 3], \"capture_truth_fingertips\": [" << m
      << ", 4, 3], \"capture_targets\": [" << m << ", 4, 3], \"capture_contacts\": ["
      << r.capture_contacts.size() / 3 << ", 3]";
  }
  j << "},\n  \"capture_fps\": " << json_number(has_capture ? r.capture_fps : 0) << "\n}\n";
  std::ofstream out(d / "header.json");
  out << j.str();
  if (!out) throw std::runtime_error("write failed: " + (d / "header.json").string());
  return a;
}

} // namespace frethand::takes
