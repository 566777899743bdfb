/* frethand C ABI: the neural fretting-hand runtime (synthesizer.hpp) for game engines and other
 * hosts that load native code through C (Unity P/Invoke, Unreal modules, Godot GDExtension).
 * C99; libraries frethand::c_static (libfrethand_c.a, position-independent, for linking into a
 * plugin) and frethand::c_shared (libfrethand_c.so). A P/Invoke binding:
 * examples/unity/Frethand.cs. The static library is C++ inside: link it with the C++ driver
 * (in CMake, enable CXX in the consuming project and find_package(frethand) does the rest) or
 * add the C++ runtime (-lstdc++ -lm) yourself; the shared library needs nothing extra.
 *
 * Use:
 *   frethand_model* model;  frethand_model_load_file("baseline.fhm", &model);
 *   frethand_synth* synth;  frethand_synth_create(model, NULL, &synth);
 *   frethand_synth_schedule_note(synth, 2, 5, 0.0, 0.25);   (string 2, fret 5 at 0 s for 0.25 s)
 *   frethand_synth_start(synth);
 *   every frame: frethand_synth_step(synth, pose, 31, rotations, 84, tips, 12, &time);
 *   frethand_synth_destroy(synth);  frethand_model_destroy(model);
 *
 * Errors: every function that can fail returns a frethand_status; FRETHAND_OK is 0. On failure
 * the outputs are left unchanged and frethand_last_error() holds one line of text saying why.
 * No C++ exception crosses this interface.
 *
 * Threads:
 *  - A model is immutable once loaded: any number of threads may create synthesizers from the
 *    same model and run them at the same time. A synthesizer keeps its model alive, so the two
 *    may be destroyed in either order; frethand_model_destroy must not run concurrently with a
 *    frethand_synth_create on that same model handle.
 *  - A synthesizer is one hand's state and is not synchronised: use each one from one thread at
 *    a time (one synthesizer per thread, or your own lock around it).
 *  - frethand_last_error() is per thread: it reports the last failure on the calling thread.
 *
 * Real time: frethand_synth_step and, once started, frethand_synth_schedule_note neither
 * allocate, lock nor throw, failures included. Loading, creating, starting and tab loading
 * allocate.
 *
 * Numbers: the pose and fingertips frethand_synth_step writes are the C++ API's doubles
 * (SynthFrame::pose, forward_kinematics of it) converted to float, bit for bit, for a C++ caller
 * built by the same compiler with the same flags as the library (the rotations are this
 * interface's own function of that pose). That takes floating-point contraction out of the
 * optimiser's hands: GCC fuses a * b + c into one FMA wherever inlining happens to expose the
 * pattern (-ffp-contract=fast, its default; and GCC 12's vectorizer even under
 * -ffp-contract=off), so on FMA targets (-march=x86-64-v3, native) the library's copy of a
 * header function and the caller's copy would round differently. The C library is therefore
 * compiled with -ffp-contract=off, and with such a GCC also -fno-tree-slp-vectorize; a C++
 * caller that wants the same bits links the CMake target frethand::exact_fp, which carries
 * exactly those flags (cmake/FrethandFloatingPoint.cmake; frethand::frethand itself imposes
 * none). tests/c_api_test.cpp checks the bits with no tolerance.
 * Builds that differ in compiler, flags or instruction set agree only to rounding, which the
 * recurrent network carries from frame to frame: compare those with a tolerance.
 */
#ifndef FRETHAND_C_API_H
#define FRETHAND_C_API_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#if defined(FRETHAND_C_BUILDING)
#define FRETHAND_C_EXPORT __declspec(dllexport)
#elif defined(FRETHAND_C_DLL)
#define FRETHAND_C_EXPORT __declspec(dllimport)
#else
#define FRETHAND_C_EXPORT
#endif
#elif defined(__GNUC__)
#define FRETHAND_C_EXPORT __attribute__((visibility("default")))
#else
#define FRETHAND_C_EXPORT
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Sizes of the step outputs, in floats. */
#define FRETHAND_POSE_SIZE 31
#define FRETHAND_JOINT_COUNT 21
#define FRETHAND_ROTATION_FLOATS (4 * FRETHAND_JOINT_COUNT)
#define FRETHAND_FINGERTIP_FLOATS 12 /* index, middle, ring, little: x, y, z each */
#define FRETHAND_BONE_OFFSET_FLOATS (3 * FRETHAND_JOINT_COUNT)
#define FRETHAND_MAX_STRINGS 8
#define FRETHAND_PLECTRUM_FLOATS 10 /* grip x, y, z, tip x, y, z, rotation x, y, z, w */

/* Incremented when a function, a struct or a meaning changes incompatibly. */
#define FRETHAND_C_ABI_VERSION 1

typedef enum frethand_status {
  FRETHAND_OK = 0,
  FRETHAND_ERROR_NULL_ARGUMENT = 1,    /* a required pointer is NULL */
  FRETHAND_ERROR_INVALID_ARGUMENT = 2, /* a value out of range (string, fret, time, fps, ...) */
  FRETHAND_ERROR_BUFFER_SIZE = 3,      /* an output array is smaller than needed */
  FRETHAND_ERROR_IO = 4,               /* a file cannot be opened or read */
  FRETHAND_ERROR_BAD_MODEL = 5,        /* not a valid model file (docs/model_format.md) */
  FRETHAND_ERROR_BAD_TAB = 6,          /* a tab file that cannot be read (format, truncation) */
  FRETHAND_ERROR_STATE = 7,            /* step before start */
  FRETHAND_ERROR_CAPACITY = 8,         /* the note buffer is full (options.note_capacity) */
  FRETHAND_ERROR_OUT_OF_MEMORY = 9,
  FRETHAND_ERROR_UNSUPPORTED = 10, /* built without the tab readers (FRETHAND_BUILD_IO=OFF) */
  FRETHAND_ERROR_INTERNAL = 11,
  FRETHAND_ERROR_NETWORK = 12 /* the network's output for a frame is not finite (a broken model) */
} frethand_status;

/* Joint-name sets of engine_skeleton.hpp: frethand, Unity Humanoid, UE5 Manny, Mixamo. */
typedef enum frethand_naming {
  FRETHAND_NAMING_FRETHAND = 0,
  FRETHAND_NAMING_UNITY = 1,
  FRETHAND_NAMING_UE5 = 2,
  FRETHAND_NAMING_MIXAMO = 3
} frethand_naming;

/* How the picking hand plays (perform/picking.hpp; `frethand play --picking`). */
typedef enum frethand_picking_mode {
  FRETHAND_PICKING_PICK = 0,    /* a plectrum: alternate picking, strums, hybrid picking */
  FRETHAND_PICKING_FINGERS = 1, /* thumb on the bass, index, middle and ring on the treble */
  FRETHAND_PICKING_AUTO = 2     /* fingers for independent voices or a sustained bass, else pick */
} frethand_picking_mode;

typedef struct frethand_model frethand_model;
typedef struct frethand_synth frethand_synth;
typedef struct frethand_picking frethand_picking;

typedef struct frethand_synth_options {
  double fps;             /* frames per second, 1..1000; default 60 */
  double hand_length;     /* metres, 0.12..0.26; default 0.193 (bone ratios of hand.hpp) */
  int32_t ik;             /* nonzero: IK refinement (paper §5.5); default 1 */
  uint32_t note_capacity; /* notes scheduled and not yet over, at most; 1..1048576, default 4096 */
} frethand_synth_options;

/* "0.1.0": the library's version. */
FRETHAND_C_EXPORT const char* frethand_version(void);
/* FRETHAND_C_ABI_VERSION of the library (compare with the header's). */
FRETHAND_C_EXPORT int frethand_abi_version(void);
/* The last failure's text on the calling thread ("" if none yet); valid until the next failing
 * call on this thread. */
FRETHAND_C_EXPORT const char* frethand_last_error(void);
/* "FRETHAND_OK", "FRETHAND_ERROR_IO", ... for a frethand_status; "unknown status" for other
 * values. (Enum parameters are passed as int so that any value a caller sends is defined.) */
FRETHAND_C_EXPORT const char* frethand_status_name(int status);

/* ---- models (weights file, docs/model_format.md) ---- */
FRETHAND_C_EXPORT frethand_status frethand_model_load_file(const char* path, frethand_model** out);
/* From memory; the bytes may be released once this returns. */
FRETHAND_C_EXPORT frethand_status frethand_model_load_memory(const void* data, size_t size,
                                                             frethand_model** out);
/* Load flags of the _with variants (0: as frethand_model_load_file / _memory).
 * FRETHAND_MODEL_HALF_WEIGHTS keeps the weights as IEEE half precision: half the memory and of
 * the bytes a frame reads, sums still in fp32 (the accuracy cost: docs/architecture.md §5).
 * A bit that names no flag is FRETHAND_ERROR_INVALID_ARGUMENT. */
#define FRETHAND_MODEL_HALF_WEIGHTS 1u
FRETHAND_C_EXPORT frethand_status frethand_model_load_file_with(const char* path, uint32_t flags,
                                                                frethand_model** out);
FRETHAND_C_EXPORT frethand_status frethand_model_load_memory_with(const void* data, size_t size,
                                                                  uint32_t flags,
                                                                  frethand_model** out);
/* NULL is allowed. Synthesizers created from the model keep working. */
FRETHAND_C_EXPORT void frethand_model_destroy(frethand_model* model);

/* ---- synthesizers: one hand each ---- */
FRETHAND_C_EXPORT void frethand_synth_options_default(frethand_synth_options* options);
/* options NULL: the defaults. The guitar is a 25.5" six-string in standard tuning until
 * frethand_synth_set_tuning or frethand_synth_load_tab changes it. */
FRETHAND_C_EXPORT frethand_status frethand_synth_create(const frethand_model* model,
                                                        const frethand_synth_options* options,
                                                        frethand_synth** out);
/* NULL is allowed. */
FRETHAND_C_EXPORT void frethand_synth_destroy(frethand_synth* synth);

/* The guitar's strings as MIDI notes, string 1 (highest-pitched) first, 1..FRETHAND_MAX_STRINGS
 * of them. Resets the synthesizer: scheduled notes are dropped and it must be started again. */
FRETHAND_C_EXPORT frethand_status frethand_synth_set_tuning(frethand_synth* synth,
                                                            const int32_t* midi_notes,
                                                            size_t count);

/* Schedules a note: string 1..string count (1 = highest-pitched), fret 0..24 (0 = open: no
 * fretting-hand goal), onset and duration in seconds from frame 0 (duration > 0), in any order.
 * Before start, notes are kept for every later start (a restart replays them). While running
 * (live input), a note goes straight into the running hand's buffer of options.note_capacity
 * notes (FRETHAND_ERROR_CAPACITY when full; notes leave it once over) and is not kept for a
 * restart; schedule it at least N_g frames (the model's look-ahead, 30 in the paper) early so
 * the network sees it coming (paper §5.2), and about a second more so the fingering planner sees
 * what follows it (Synthesizer::live_lead()). Notes scheduled before start are fingered by the
 * planner over the whole piece (fingering.hpp); live notes by its fixed-lag form as they arrive
 * (live_fingering.hpp: a note's finger may change until the frames a step reads ahead reach
 * it), without allocating. */
FRETHAND_C_EXPORT frethand_status frethand_synth_schedule_note(frethand_synth* synth,
                                                               int32_t string, int32_t fret,
                                                               double onset, double duration);

/* Schedules a live note given by its pitch only (MIDI 0..127, as a keyboard or a MIDI stream
 * gives it), onset and duration as frethand_synth_schedule_note, while the neural synthesizer
 * runs: the live planner chooses its string and fret (within the tuning, frets 0..24) with the
 * finger and hand position as the notes arrive, by the costs of the whole-piece string
 * assignment, without allocating; a pitch no string reaches is not played.
 * FRETHAND_ERROR_STATE before start or with the procedural performer (load a MIDI file with
 * frethand_synth_load_tab instead). */
FRETHAND_C_EXPORT frethand_status frethand_synth_schedule_pitch(frethand_synth* synth,
                                                                int32_t pitch, double onset,
                                                                double duration);

/* Reads a tab file in any format `frethand notes` reads (ASCII tab, MusicXML/.mxl, GP3-5, GPX,
 * GP7/8, JAMS, alphaTex, MIDI, notes JSON) and replaces the synthesizer's notes and tuning with
 * it, as the CLI does: notes with only a pitch (MIDI, MusicXML without TAB) placed on strings
 * and frets in the file's tuning (standard where it names none; those that find no place are
 * left out: frethand_synth_dropped_note_count), frets from the nut as the hand presses them (a
 * capo's frets are written from it: fret f is pressed at the capo + f, its open strings stay 0),
 * as played, through repeats, alternate endings
 * and D.C./D.S./Coda/Fine jumps (a jump whose target is missing is not taken). tempo_bpm > 0 sets
 * the tempo of tempo-less formats (0: the file's or 120); track -1 is every stringed track, else a
 * 0-based track index. end_time (may be NULL) receives the end of the last note in seconds. The
 * synthesizer must be started afterwards. Same as frethand_synth_load_tab_with(..., 0, end_time).
 */
FRETHAND_C_EXPORT frethand_status frethand_synth_load_tab(frethand_synth* synth, const char* path,
                                                          double tempo_bpm, int32_t track,
                                                          double* end_time);

/* Flags of frethand_synth_load_tab_with. */
enum {
  /* each bar once, in the order the file writes them (no repeats, endings or jumps) */
  FRETHAND_LOAD_AS_WRITTEN = 1
};
/* frethand_synth_load_tab with flags (FRETHAND_LOAD_*, or'ed; unknown bits are
 * FRETHAND_ERROR_INVALID_ARGUMENT). */
FRETHAND_C_EXPORT frethand_status frethand_synth_load_tab_with(frethand_synth* synth,
                                                               const char* path, double tempo_bpm,
                                                               int32_t track, uint32_t flags,
                                                               double* end_time);

/* ---- tabs in memory: read once, then list, schedule, evaluate or export (hosts without files,
 * such as a browser, and tools that show the notes) ---- */
typedef struct frethand_tab frethand_tab;

/* One note of a tab, as the tab reader gives it (plan/score.hpp Note). */
typedef struct frethand_note {
  double onset;    /* seconds from the start */
  double duration; /* seconds */
  int32_t string;  /* 1..string count, 1 = highest-pitched */
  int32_t fret;    /* from the nut; 0 = open string (also under a capo) */
  int32_t finger;  /* the file's fretting finger: 0 thumb, 1 index .. 4 little; -1 none */
  int32_t track;   /* 0-based index of the file's track */
} frethand_note;

/* Reads `size` bytes of a tab in any format frethand_synth_load_tab reads, with its tempo_bpm,
 * track and flags (FRETHAND_LOAD_*). `name`, the file's name, is a hint for the format beside the
 * content and starts every error text ("NAME:LINE:COL: ..." or "NAME: offset N: ..."). The bytes
 * may be released once this returns. */
FRETHAND_C_EXPORT frethand_status frethand_tab_read_memory(const void* data, size_t size,
                                                           const char* name, double tempo_bpm,
                                                           int32_t track, uint32_t flags,
                                                           frethand_tab** out);
/* NULL is allowed. */
FRETHAND_C_EXPORT void frethand_tab_destroy(frethand_tab* tab);
/* How many notes the tab holds (0 for NULL). */
FRETHAND_C_EXPORT size_t frethand_tab_note_count(const frethand_tab* tab);
/* Copies the notes, by onset then string, into `notes` (count: its capacity in notes, at least
 * frethand_tab_note_count). */
FRETHAND_C_EXPORT frethand_status frethand_tab_notes(const frethand_tab* tab, frethand_note* notes,
                                                     size_t count);
/* The end of the last note in seconds (0 for NULL or no notes). */
FRETHAND_C_EXPORT double frethand_tab_end_time(const frethand_tab* tab);
/* Writes the first min(count, strings) string tunings as MIDI notes, string 1 first, and returns
 * the tab's string count (0 for NULL). */
FRETHAND_C_EXPORT size_t frethand_tab_tuning(const frethand_tab* tab, int32_t* midi_notes,
                                             size_t count);
/* Replaces the synthesizer's notes and tuning with the tab's, as frethand_synth_load_tab does
 * with a file; the synthesizer must be started afterwards. */
FRETHAND_C_EXPORT frethand_status frethand_synth_schedule_tab(frethand_synth* synth,
                                                              const frethand_tab* tab);
/* How many notes with only a pitch the tab left out because they found no place on the strings
 * (a pitch outside the tuning, a chord beyond the hand's reach); 0 for NULL. */
FRETHAND_C_EXPORT size_t frethand_tab_dropped_note_count(const frethand_tab* tab);
/* The same for the tab the synthesizer loaded or scheduled last (0 for NULL or none). */
FRETHAND_C_EXPORT size_t frethand_synth_dropped_note_count(const frethand_synth* synth);

/* What `frethand eval` reports of a take (eval/metrics.hpp, docs/architecture.md §3). */
typedef struct frethand_evaluation {
  double precision, recall, f1;                   /* per frame, averaged (paper §6.2) */
  double micro_precision, micro_recall, micro_f1; /* summed over frames */
  double max_penetration;                         /* metres, the deepest finger point in the neck */
  double wrist_jerk;                              /* m/s^3, mean over the frames */
  int32_t joint_limit_violations;                 /* DOFs outside Table 2's limits, summed */
} frethand_evaluation;

/* Scores `frames` poses (frames x FRETHAND_POSE_SIZE floats, as frethand_synth_step writes them,
 * frame k at k / fps) performed from the tab by a hand of hand_length metres (0.193: the
 * default). */
FRETHAND_C_EXPORT frethand_status frethand_tab_evaluate(const frethand_tab* tab, const float* poses,
                                                        size_t frames, double fps,
                                                        double hand_length,
                                                        frethand_evaluation* out);
/* Writes those poses as the glTF 2.0 take `frethand play -o PATH` writes (hand and guitar meshes,
 * goal and contact markers; docs/skeleton.md), joints named by `naming` (a frethand_naming): PATH
 * ending in .glb (one file) or .gltf (with PATH's stem .bin beside it). */
FRETHAND_C_EXPORT frethand_status frethand_tab_write_gltf(const frethand_tab* tab,
                                                          const float* poses, size_t frames,
                                                          double fps, double hand_length,
                                                          int naming, const char* path);

/* A synthesizer without a network: the procedural performer (planner + IK,
 * perform/procedural.hpp; `frethand play --performer procedural --seed N`). Each start performs
 * the scheduled notes ahead of time (allocating); step then plays those frames, the last one held
 * after the end (options->ik is unused). Notes scheduled while it runs and
 * frethand_synth_start_from_pose are FRETHAND_ERROR_STATE. */
FRETHAND_C_EXPORT frethand_status frethand_synth_create_procedural(
    const frethand_synth_options* options, uint64_t seed, frethand_synth** out);

/* Starts at frame 0 (time 0) with the paper's initial pose (§5.4): the teacher's pose for the
 * first scheduled note or chord, the rest pose if none. Every start builds the hand anew from
 * the notes scheduled before start or read by frethand_synth_load_tab. */
FRETHAND_C_EXPORT frethand_status frethand_synth_start(frethand_synth* synth);
/* Starts at frame 0 from a given 31-value pose (clamped to the model's limits). */
FRETHAND_C_EXPORT frethand_status frethand_synth_start_from_pose(frethand_synth* synth,
                                                                 const float* pose, size_t count);

/* The next frame (frame k is at time k / fps). Each output may be NULL (not wanted); a non-NULL
 * output's count is its capacity in floats and must be at least FRETHAND_POSE_SIZE,
 * FRETHAND_ROTATION_FLOATS (joint order of hand.hpp, x y z w each) or FRETHAND_FINGERTIP_FLOATS.
 * time (may be NULL) receives the frame's time in seconds. Frames and conventions: top of file.
 * FRETHAND_ERROR_NETWORK: the network failed on this frame; the synthesizer has still moved on
 * one frame, holding the previous frame's pose, the outputs are left unchanged, and the next call
 * tries the network again. */
FRETHAND_C_EXPORT frethand_status frethand_synth_step(frethand_synth* synth, float* pose,
                                                      size_t pose_count, float* rotations,
                                                      size_t rotation_count, float* fingertips,
                                                      size_t fingertip_count, double* time);

/* How many frames a take of `seconds` spans at `fps` (frame k at k / fps, the last one showing the
 * end itself): frethand play renders a tab's end_time + 0.5 s in frethand_frame_count(end_time +
 * 0.5, fps) frames. 0 if seconds is negative or not finite, or fps is not positive. */
FRETHAND_C_EXPORT size_t frethand_frame_count(double seconds, double fps);

/* ---- skeleton, for building the engine's bone hierarchy ---- */
/* Parent of a joint (hand.hpp order, 0 = wrist whose parent is the neck: -1); -1 if out of range.
 */
FRETHAND_C_EXPORT int frethand_joint_parent(int joint);
/* The joint's name in a naming set (a frethand_naming); NULL if either is out of range. Static
 * storage. */
FRETHAND_C_EXPORT const char* frethand_joint_name(int joint, int naming);
/* Every joint's constant offset from its parent in the parent's engine frame (x, y, z metres;
 * the wrist's entry is 0: its translation is animated), for the synthesizer's hand size. */
FRETHAND_C_EXPORT frethand_status frethand_synth_bone_offsets(const frethand_synth* synth,
                                                              float* offsets, size_t count);

/* ---- the picking (right) hand (perform/picking.hpp, docs/skeleton.md §6) ----
 * Procedural, no model: it plans the tab's plucks at creation (allocating) and computes any frame
 * on demand without allocating. Its pose is in the picking frame, which is the engine frame, so
 * nothing is mirrored: the 21 joints, pose layout and bone hierarchy are the fretting hand's, the
 * names frethand_picking_joint_name's. Put its wrist under the same neck root as the fretting
 * hand's. One handle per thread at a time (frethand_picking_frame keeps the last rotations). */
/* For a loaded tab: mode a frethand_picking_mode, fps 1..1000, hand_length 0.12..0.26 m. */
FRETHAND_C_EXPORT frethand_status frethand_picking_create(const frethand_tab* tab, int32_t mode,
                                                          double fps, double hand_length,
                                                          frethand_picking** out);
/* NULL is allowed. */
FRETHAND_C_EXPORT void frethand_picking_destroy(frethand_picking* picking);
/* The mode it plays: FRETHAND_PICKING_PICK or _FINGERS (auto resolved); -1 for NULL. */
FRETHAND_C_EXPORT int32_t frethand_picking_mode_of(const frethand_picking* picking);
/* Frames up to the tab's end + 0.5 s, as `frethand play` renders (0 for NULL); later frames hold
 * the hand at rest. */
FRETHAND_C_EXPORT size_t frethand_picking_frame_count(const frethand_picking* picking);
/* Frame k (time k / fps). Each output may be NULL; a non-NULL one's count is its capacity in
 * floats: pose FRETHAND_POSE_SIZE (hand.hpp's layout in the picking frame: [0..2] is the wrist's
 * engine-frame position), rotations FRETHAND_ROTATION_FLOATS (every joint's local rotation in the
 * engine frame, x y z w, the sign nearest the previous call's), plectrum FRETHAND_PLECTRUM_FLOATS
 * (its grip centre and tip and its rotation, the wrist's, in the engine frame; zeros and the
 * identity when the hand plays with its fingers). Neither allocates nor fails on a valid call. */
FRETHAND_C_EXPORT frethand_status frethand_picking_frame(frethand_picking* picking, size_t frame,
                                                         float* pose, size_t pose_count,
                                                         float* rotations, size_t rotation_count,
                                                         float* plectrum, size_t plectrum_count);
/* A picking-hand joint's name in a naming set (Unity Right*, UE5 *_r, Mixamo RightHand*,
 * frethand's *_r); NULL if either is out of range. Static storage. */
FRETHAND_C_EXPORT const char* frethand_picking_joint_name(int joint, int naming);
/* Its joints' constant offsets from their parents in the engine frame, as
 * frethand_synth_bone_offsets gives the fretting hand's. */
FRETHAND_C_EXPORT frethand_status frethand_picking_bone_offsets(const frethand_picking* picking,
                                                                float* offsets, size_t count);

#ifdef __cplusplus
}
#endif

#endif /* FRETHAND_C_API_H */
