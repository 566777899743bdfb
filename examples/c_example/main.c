/* frethand_c_example: plays a tab file through the C ABI and prints one CSV row per frame.
 *
 *   frethand_c_example [--model PATH] [--no-ik] [--fps N] [--tempo BPM] [--track N] [--time]
 *                      FILE
 *
 * The model is --model, else $FRETHAND_MODEL, else the shipped Baseline
 * (weights_tool/models/baseline.fhm, or the installed share/frethand/models/baseline.fhm).
 * Output: a header row, then per frame: frame, time, the 31 pose values (fretboard frame, hand.hpp
 * order), every joint's local quaternion (engine frame, x y z w) and the fingertips of index..
 * little (engine frame, x y z), floats printed with 9 significant digits (exact round trip).
 * It plays half a second past the last note, as `frethand play` does. --time prints no CSV but
 * the wall-clock time of frethand_synth_step: the take played 5 times from the start, the median
 * of the passes' mean per frame (web/test/page_test.mjs compares the browser's with it). */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <frethand/c_api.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static const char* default_model(void) {
  static const char source[] = FRETHAND_SOURCE_MODELS "/baseline.fhm";
  FILE* f = fopen(source, "rb");
  if (f) {
    fclose(f);
    return source;
  }
  return FRETHAND_INSTALLED_MODELS "/baseline.fhm";
}

static int usage(const char* why) {
  fprintf(stderr,
          "frethand_c_example: %s\n"
          "usage: frethand_c_example [--model PATH] [--no-ik] [--fps N] [--tempo BPM] "
          "[--track N] [--time] FILE\n",
          why);
  return 2;
}

/* Prints the C ABI's reason for a failed call and returns the exit code. */
static int failed(const char* call, frethand_status s) {
  fprintf(stderr, "frethand_c_example: %s: %s: %s\n", call, frethand_status_name(s),
          frethand_last_error());
  return 1;
}

static void print_header(void) {
  int i, j;
  printf("frame,time");
  for (i = 0; i < FRETHAND_POSE_SIZE; ++i) printf(",pose_%d", i);
  for (j = 0; j < FRETHAND_JOINT_COUNT; ++j) {
    const char* name = frethand_joint_name(j, FRETHAND_NAMING_FRETHAND);
    printf(",%s_qx,%s_qy,%s_qz,%s_qw", name, name, name, name);
  }
  for (i = 1; i <= 4; ++i) printf(",tip%d_x,tip%d_y,tip%d_z", i, i, i);
  printf("\n");
}

static void print_floats(const float* v, int n) {
  int i;
  for (i = 0; i < n; ++i) printf(",%.9g", (double)v[i]);
}

static double seconds_now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int by_value(const void* a, const void* b) {
  const double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

/* --time: `passes` plays of the whole take, each from frethand_synth_start. */
static frethand_status time_steps(frethand_synth* synth, long frames, const char* file) {
  enum { passes = 5 };
  double per_frame[passes];
  float pose[FRETHAND_POSE_SIZE], rotations[FRETHAND_ROTATION_FLOATS],
      tips[FRETHAND_FINGERTIP_FLOATS];
  int p;
  long k;
  for (p = 0; p < passes; ++p) {
    frethand_status s = frethand_synth_start(synth);
    const double start = seconds_now();
    for (k = 0; k < frames && s == FRETHAND_OK; ++k)
      s = frethand_synth_step(synth, pose, FRETHAND_POSE_SIZE, rotations, FRETHAND_ROTATION_FLOATS,
                              tips, FRETHAND_FINGERTIP_FLOATS, NULL);
    if (s != FRETHAND_OK) return s;
    per_frame[p] = (seconds_now() - start) / (double)frames;
  }
  qsort(per_frame, passes, sizeof per_frame[0], by_value);
  printf("%s: %ld frames x %d passes, median %.2f us per frame\n", file, frames, (int)passes,
         1e6 * per_frame[passes / 2]);
  return FRETHAND_OK;
}

int main(int argc, char** argv) {
  const char* file = NULL;
  const char* model_path = getenv("FRETHAND_MODEL");
  double tempo = 0, end_time = 0;
  int track = -1, timed = 0, i;
  long frames, k;
  frethand_synth_options options;
  frethand_model* model = NULL;
  frethand_synth* synth = NULL;
  frethand_status s;
  float pose[FRETHAND_POSE_SIZE], rotations[FRETHAND_ROTATION_FLOATS],
      tips[FRETHAND_FINGERTIP_FLOATS];
  double time = 0;

  frethand_synth_options_default(&options);
  for (i = 1; i < argc; ++i) {
    const int has_value = i + 1 < argc;
    if (strcmp(argv[i], "--model") == 0 && has_value) {
      model_path = argv[++i];
    } else if (strcmp(argv[i], "--no-ik") == 0) {
      options.ik = 0;
    } else if (strcmp(argv[i], "--fps") == 0 && has_value) {
      options.fps = atof(argv[++i]);
    } else if (strcmp(argv[i], "--tempo") == 0 && has_value) {
      tempo = atof(argv[++i]);
    } else if (strcmp(argv[i], "--track") == 0 && has_value) {
      track = atoi(argv[++i]);
    } else if (strcmp(argv[i], "--time") == 0) {
      timed = 1;
    } else if (argv[i][0] != '-' && !file) {
      file = argv[i];
    } else {
      return usage("bad argument");
    }
  }
  if (!file) return usage("no tab FILE given");
  if (!model_path || !*model_path) model_path = default_model();

  s = frethand_model_load_file(model_path, &model);
  if (s != FRETHAND_OK) return failed("frethand_model_load_file", s);
  s = frethand_synth_create(model, &options, &synth);
  /* The synthesizer keeps the model alive: the handle can go now. */
  frethand_model_destroy(model);
  if (s != FRETHAND_OK) return failed("frethand_synth_create", s);
  s = frethand_synth_load_tab(synth, file, tempo, track, &end_time);
  if (s == FRETHAND_OK) s = frethand_synth_start(synth);
  if (s != FRETHAND_OK) {
    frethand_synth_destroy(synth);
    return failed("loading the tab", s);
  }

  frames = (long)frethand_frame_count(end_time + 0.5, options.fps);
  if (timed) {
    s = time_steps(synth, frames, file);
    frethand_synth_destroy(synth);
    return s == FRETHAND_OK ? 0 : failed("frethand_synth_step", s);
  }
  print_header();
  for (k = 0; k < frames; ++k) {
    s = frethand_synth_step(synth, pose, FRETHAND_POSE_SIZE, rotations, FRETHAND_ROTATION_FLOATS,
                            tips, FRETHAND_FINGERTIP_FLOATS, &time);
    if (s != FRETHAND_OK) break;
    printf("%ld,%.6f", k, time);
    print_floats(pose, FRETHAND_POSE_SIZE);
    print_floats(rotations, FRETHAND_ROTATION_FLOATS);
    print_floats(tips, FRETHAND_FINGERTIP_FLOATS);
    printf("\n");
  }
  frethand_synth_destroy(synth);
  return s == FRETHAND_OK ? 0 : failed("frethand_synth_step", s);
}
